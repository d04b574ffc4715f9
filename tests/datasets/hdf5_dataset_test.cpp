// Datasets on real HDF5 files: written by `pacstudio collect`, read back,
// replayed against the simulator, damaged on purpose.
#include "datasets/hdf5_dataset.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "tests/support/test_paths.h"

namespace pac {
namespace {

std::filesystem::path Collect(const std::string& name, const std::string& args) {
  // A folder per file: tests run in parallel and OutputDir empties its folder.
  const auto file = test::OutputDir("dataset_" + std::filesystem::path(name).stem().string()) / name;
  std::filesystem::remove(file);
  const auto r = test::RunPacstudio("collect --expert --out " + file.string() + " " + args, "env -u DISPLAY");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return file;
}

TEST(DatasetTest, CollectedPushDemosReadBackAndReplayToTheSameObservations) {
  const auto file = Collect("push.hdf5", "--task push-easy --envs 3:5 --per-env 2");
  const Dataset d = Dataset::Open(file);
  ASSERT_EQ(d.demos().size(), 4u);
  EXPECT_EQ(d.env_args()["task"], "push-easy");
  const auto task = MakeTask("push-easy");
  EglContext context;
  Renderer renderer;
  for (const auto& s : d.demos()) {
    const DemoRecord r = d.Read(s.name);
    // The stored environment is the one the task samples for that seed and index.
    const EnvSpec spec = task->Sample(r.env.seed, r.env.index);
    EXPECT_EQ(r.env.params, spec.params) << s.name;
    ASSERT_EQ(r.num_samples(), s.num_samples);
    ASSERT_EQ(r.depth.size(), r.actions.size());
    ASSERT_EQ(r.obs_state.size(), r.actions.size());
    EXPECT_EQ(r.rewards.back(), 1.0f);  // the expert succeeded on its last step
    // Replay: rebuild the environment from the file alone, re-simulate the
    // stored actions, re-render each observation.
    auto env = task->Make(r.env, &renderer);
    double worst = 0.0;
    for (int t = 0; t < r.num_samples(); ++t) {
      const Observation& o = env->Observe();
      for (std::size_t p = 0; p < o.depth.data.size(); ++p) {
        worst = std::max(worst, static_cast<double>(std::abs(o.depth.data[p] - r.depth[static_cast<std::size_t>(t)].data[p])));
      }
      EXPECT_TRUE(o.state.cast<float>().isApprox(r.obs_state[static_cast<std::size_t>(t)], 1e-6f)) << s.name << " step " << t;
      env->Act(r.actions[static_cast<std::size_t>(t)].cast<double>());
    }
    EXPECT_LT(worst, 1e-5) << s.name << ": re-rendered depth differs from the stored";
    EXPECT_TRUE(env->done() && env->success()) << s.name;
  }
}

TEST(DatasetTest, NavAndGraspDemosStoreTheirObservations) {
  const auto nav = Dataset::Open(Collect("nav.hdf5", "--task nav --envs 0:1 --per-env 2"));
  ASSERT_EQ(nav.demos().size(), 2u);
  const DemoRecord r = nav.Read("demo_1");
  ASSERT_EQ(r.rgb.size(), r.actions.size());
  EXPECT_EQ(r.rgb.front().width, 200);
  EXPECT_EQ(r.depth.front().height, 200);
  EXPECT_EQ(r.actions.front().size(), 4);
  EXPECT_EQ(r.demo, 1);
  const auto grasp = Dataset::Open(Collect("grasp.hdf5", "--task grasp --envs 0:1 --per-env 5"));
  ASSERT_EQ(grasp.demos().size(), 5u);
  for (const auto& s : grasp.demos()) EXPECT_EQ(s.num_samples, 1);  // T = 1: one image, one grasp
  EXPECT_EQ(grasp.Read("demo_4").depth.front().width, 128);
}

// A prior's checkpoint names its dataset by the hash of the file's bytes, and
// a kept checkpoint resumes elsewhere on the demos its collect line makes
// again: the same collection must write the same bytes, whenever it runs
// (HDF5 stamped every object with the clock before).
TEST(DatasetTest, TheSameCollectionWritesTheSameBytesInAnotherSecond) {
  const auto read = [](const std::filesystem::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const auto first = Collect("again_1.hdf5", "--task nav --envs 0:1 --per-env 1");
  const std::time_t written = std::time(nullptr);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::time(nullptr) == written && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(std::time(nullptr), written);
  const auto second = Collect("again_2.hdf5", "--task nav --envs 0:1 --per-env 1");
  const std::string a = read(first), b = read(second);
  ASSERT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << first << " and " << second << " differ";
}

TEST(DatasetTest, H5pyReadsTheRobomimicLayout) {
  const auto file = Collect("for_h5py.hdf5", "--task push-easy --envs 0:1");
  const std::string script =
      "import h5py, json\n"
      "f = h5py.File('" + file.string() + "', 'r')\n"
      "d = f['data']\n"
      "assert json.loads(d.attrs['env_args'])['task'] == 'push-easy'\n"
      "g = d['demo_0']\n"
      "n = int(g.attrs['num_samples'])\n"
      "assert d.attrs['total'] == n and g['actions'].shape == (n, 2) and g['actions'].dtype == 'float32'\n"
      "assert g['dones'][-1] == 1 and g['dones'][:-1].sum() == 0\n"
      "assert g['obs/depth'].shape == (n, 150, 150, 1) and g['obs/depth'].chunks == (1, 150, 150, 1)\n"
      "assert g['obs/depth'].compression == 'gzip'\n"
      "assert json.loads(g.attrs['env'])['index'] == 0\n"
      "# robomimic's readers, as its FileUtils has them: the env metadata's three keys,\n"
      "# the action dimension from data/<first demo>/actions, every obs key's shape.\n"
      "meta = json.loads(d.attrs['env_args'])\n"
      "assert meta['env_name'] == 'pacstudio/push-easy' and meta['type'] == 2 and meta['env_kwargs']['task'] == 'push-easy', meta\n"
      "first = list(d.keys())[0]\n"
      "assert d[first + '/actions'].shape[1] == 2\n"
      "shapes = {k: d[first + '/obs/' + k].shape[1:] for k in d[first + '/obs']}\n"
      "assert shapes == {'depth': (150, 150, 1), 'state': (12,)}, shapes\n"
      "print('h5py ok', n)\n";
  const auto py = file.parent_path() / "check.py";
  std::ofstream(py) << script;
  const int rc = std::system(("/usr/bin/python3 " + py.string()).c_str());
  EXPECT_EQ(rc, 0) << "h5py could not read the file as robomimic's layout";
}

TEST(DatasetTest, ResumingAddsOnlyWhatIsMissingAndAnExistingFileIsNotOverwritten) {
  const auto file = Collect("resume.hdf5", "--task push-easy --envs 0:2");
  ASSERT_EQ(Dataset::Open(file).demos().size(), 2u);
  const auto again = test::RunPacstudio("collect --expert --task push-easy --envs 0:2 --out " + file.string(), "env -u DISPLAY");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find(file.string() + " exists"), std::string::npos) << again.err;
  const auto resumed = test::RunPacstudio("collect --expert --task push-easy --envs 0:4 --resume --out " + file.string(), "env -u DISPLAY");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const Dataset d = Dataset::Open(file);
  ASSERT_EQ(d.demos().size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(d.demos()[static_cast<std::size_t>(k)].env.index, k);
}

// A process killed while creating a dataset leaves only FILE.tmp, half an HDF5
// file at most; FILE itself appears whole or not at all (a CI run's pipeline,
// killed the moment FILE appeared, found "is not an HDF5 file" on resuming).
// The next collection starts over that leftover and removes it.
TEST(DatasetTest, ACreationCutShortLeavesNoFileAndTheNextCollectionStartsClean) {
  const auto dir = test::OutputDir("dataset_cut_short");
  const auto file = dir / "demos.hdf5", tmp = dir / "demos.hdf5.tmp";
  std::ofstream(tmp) << "\x89HDF\r\n";  // the first bytes of a file that was never finished
  ASSERT_FALSE(std::filesystem::exists(file));
  const auto r = test::RunPacstudio("collect --expert --task push-easy --envs 0:1 --out " + file.string(), "env -u DISPLAY");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Dataset::Open(file).demos().size(), 1u);
  EXPECT_FALSE(std::filesystem::exists(tmp)) << "the leftover was made into the file";
  EXPECT_TRUE(ValidateDataset(file).empty());
}

TEST(DatasetTest, AKilledCollectLeavesAValidFileWithEveryCompletedDemo) {
  const auto dir = test::OutputDir("datasets_kill");
  const auto file = dir / "killed.hdf5";
  const auto log = dir / "collect.log";
  std::filesystem::remove(file);
  // Kill -9 once a progress line reports at least 5 demos written, whatever is
  // in flight. (Into a file, collect writes its progress line at once, then
  // at most every 30 s: the line to wait for is the first that says 5 or more.)
  const auto script = dir / "kill.sh";
  std::ofstream(script) << "env -u DISPLAY '" << test::PacstudioBinary() << "' collect --expert --task push-easy --envs 0:1000 --out '"
                        << file.string() << "' 2> '" << log.string() << "' &\n"
                        << "P=$!\n"
                        << "while :; do\n"
                        << "  N=$(tr '\\r' '\\n' < '" << log.string() << "' | grep -o '[0-9]* demos in the file' | tail -n 1 | cut -d ' ' -f 1)\n"
                        << "  [ \"${N:-0}\" -ge 5 ] && break\n"
                        << "  kill -0 $P || exit 1\n  sleep 0.02\ndone\n"
                        << "sleep 0.05\nkill -9 $P\nwait $P\nexit 0\n";
  ASSERT_EQ(std::system(("sh '" + script.string() + "'").c_str()), 0) << "collect ended before it could be killed";
  // What the log last reported is what the file must hold (or one more, written before the kill).
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::smatch m;
  int reported = 0;
  for (auto it = text.cbegin(); std::regex_search(it, text.cend(), m, std::regex("(\\d+) demos in the file")); it = m.suffix().first) {
    reported = std::stoi(m[1]);
  }
  ASSERT_GE(reported, 5);
  EXPECT_TRUE(ValidateDataset(file).empty()) << ValidateDataset(file).front();
  const Dataset d = Dataset::Open(file);
  EXPECT_GE(static_cast<int>(d.demos().size()), reported);
  EXPECT_LE(static_cast<int>(d.demos().size()), reported + 1);
  for (const auto& s : d.demos()) EXPECT_EQ(d.Read(s.name).num_samples(), s.num_samples);
  // dataset validate, as a user runs it, agrees.
  const auto r = test::RunPacstudio("dataset validate " + file.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(DatasetTest, ReplayAndDeleteAsAUserRunsThem) {
  const auto file = Collect("edit.hdf5", "--task push-hard --envs 5:8 --keep-failed");
  const auto replay = test::RunPacstudio("dataset replay --json " + file.string(), "env -u DISPLAY");
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  const auto j = nlohmann::json::parse(replay.out);
  ASSERT_EQ(j.size(), 3u);
  for (const auto& d : j) {
    EXPECT_EQ(d["replayed_success"], d["stored_success"]) << d;
    EXPECT_EQ(d["max_depth_difference_m"].get<double>(), 0.0) << d;  // the same renderer, the same simulation
  }
  // What another tool put there, which pacstudio does not know: an attribute
  // of the root and of data (a string and an array), a group at the root.
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hsize_t three = 3;
    const double values[3] = {1.5, 2.5, 3.5};
    const hid_t space = H5Screate_simple(1, &three, nullptr);
    const hid_t data = H5Gopen2(f, "data", H5P_DEFAULT);
    const hid_t a = H5Acreate2(data, "their_weights", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Awrite(a, H5T_NATIVE_DOUBLE, values), 0);
    H5Aclose(a);
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, H5T_VARIABLE);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const char* note = "annotated by hand";
    const hid_t b = H5Acreate2(f, "their_note", str, scalar, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Awrite(b, str, &note), 0);
    H5Aclose(b);
    const hid_t g = H5Gcreate2(f, "their_group", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    H5Sclose(scalar);
    H5Tclose(str);
    H5Gclose(data);
    H5Sclose(space);
    H5Fclose(f);
  }
  const auto del = test::RunPacstudio("dataset delete " + file.string() + " --demo 1");
  ASSERT_EQ(del.exit_code, 0) << del.err;
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    double values[3] = {0, 0, 0};
    const hid_t a = H5Aopen_by_name(f, "data", "their_weights", H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(a, 0) << "data's foreign attribute was dropped";
    ASSERT_GE(H5Aread(a, H5T_NATIVE_DOUBLE, values), 0);
    EXPECT_EQ(values[2], 3.5);
    H5Aclose(a);
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, H5T_VARIABLE);
    char* note = nullptr;
    const hid_t b = H5Aopen(f, "their_note", H5P_DEFAULT);
    ASSERT_GE(b, 0) << "the root's foreign attribute was dropped";
    ASSERT_GE(H5Aread(b, str, &note), 0);
    EXPECT_STREQ(note, "annotated by hand");
    H5free_memory(note);
    H5Aclose(b);
    H5Tclose(str);
    EXPECT_GT(H5Lexists(f, "their_group", H5P_DEFAULT), 0) << "the foreign group was dropped";
    H5Fclose(f);
  }
  const Dataset d = Dataset::Open(file);
  ASSERT_EQ(d.demos().size(), 2u);
  EXPECT_EQ(d.demos()[1].name, "demo_1");
  EXPECT_EQ(d.demos()[1].env.index, 7);  // environment 7's demo moved up
  EXPECT_EQ(d.Read("demo_1").num_samples(), d.demos()[1].num_samples);
  EXPECT_TRUE(ValidateDataset(file).empty());
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".compacting"));
  const auto missing = test::RunPacstudio("dataset delete " + file.string() + " --demo 9");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no demo 'demo_9'"), std::string::npos) << missing.err;
}

TEST(DatasetTest, SplitWritesRobomimicMasksThatFollowDeletions) {
  const auto file = Collect("split.hdf5", "--task push-easy --envs 0:10");
  const auto r = test::RunPacstudio("dataset split " + file.string() + " --valid-fraction 0.2 --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Dataset d = Dataset::Open(file);
  auto train = d.Mask("train"), valid = d.Mask("valid");
  ASSERT_EQ(valid.size(), 2u);
  ASSERT_EQ(train.size(), 8u);
  std::vector<std::string> all = train;
  all.insert(all.end(), valid.begin(), valid.end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(std::unique(all.begin(), all.end()), all.end());  // disjoint, and together every demo
  // h5py reads the masks as robomimic does (fixed-length byte strings).
  const auto py = file.parent_path() / "masks.py";
  std::ofstream(py) << "import h5py\nf = h5py.File('" << file.string() << "', 'r')\n"
                    << "v = [x.decode() for x in f['mask/valid'][:]]\nassert v == " << "['" << valid[0] << "', '" << valid[1] << "']\n";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + py.string()).c_str()), 0);
  // Deleting a validation demo renumbers the rest; the masks follow: the
  // other validation demo is still the same episode under its new name.
  const auto env_of = [](const Dataset& ds, const std::string& name) {
    for (const auto& s : ds.demos()) {
      if (s.name == name) return s.env.index;
    }
    return std::int64_t{-1};
  };
  const std::int64_t other_env = env_of(d, valid[1]);
  const int gone = std::stoi(valid[0].substr(5));
  ASSERT_EQ(test::RunPacstudio("dataset delete " + file.string() + " --demo " + std::to_string(gone)).exit_code, 0);
  d = Dataset::Open(file);
  train = d.Mask("train");
  valid = d.Mask("valid");
  EXPECT_EQ(train.size(), 8u);
  ASSERT_EQ(valid.size(), 1u);
  EXPECT_EQ(env_of(d, valid[0]), other_env);
  EXPECT_NE(valid[0], "demo_9");  // ten demos less one: demo_0..demo_8
  EXPECT_TRUE(ValidateDataset(file).empty());
}

TEST(DatasetTest, ValidateNamesTruncatedForeignAndIncompleteFiles) {
  const auto good = Collect("good.hdf5", "--task push-easy --envs 0:2");
  const auto dir = test::OutputDir("datasets_bad");
  auto expect_rejected = [](const std::filesystem::path& f, const std::string& what) {
    const auto r = test::RunPacstudio("dataset validate " + f.string());
    EXPECT_EQ(r.exit_code, 1) << f;
    EXPECT_NE(r.err.find(f.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  };
  // Truncated: the first 60% of a good file.
  const auto truncated = dir / "truncated.hdf5";
  std::filesystem::copy_file(good, truncated, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(good) * 6 / 10);
  expect_rejected(truncated, "truncated or damaged");
  // Not HDF5 at all.
  std::ofstream(dir / "notes.hdf5") << "these are my notes, not a dataset\n";
  expect_rejected(dir / "notes.hdf5", "is not an HDF5 file");
  // A demo without its actions.
  const auto missing = dir / "no_actions.hdf5";
  std::filesystem::copy_file(good, missing, std::filesystem::copy_options::overwrite_existing);
  {
    const hid_t f = H5Fopen(missing.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "data/demo_1/actions", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  expect_rejected(missing, "demo_1 has no 'actions'");
  const auto ok = test::RunPacstudio("dataset validate " + good.string());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("valid, 2 demos"), std::string::npos) << ok.out;
}

// Files whose structure is right but whose contents no reader can take: a NaN
// action, depth stored 1-D, actions 0 wide. validate names the demo and the
// array (it called them valid), and train-prior refuses the NaN rather than
// train to NaN losses.
TEST(DatasetTest, NonFiniteValuesAndWrongShapesAreNamedByValidateAndTraining) {
  const auto good = Collect("contents.hdf5", "--task push-easy --envs 0:2");
  const auto dir = test::OutputDir("datasets_contents");
  const struct {
    const char* name;
    const char* edit;  // Python on h5py's File f
    const char* what;
  } cases[] = {
      {"nan_action", "a = f['data/demo_0/actions']; v = a[()]; v[1, 0] = float('nan'); a[...] = v", "demo_0/actions holds nan in row 1"},
      {"inf_depth", "a = f['data/demo_1/obs/depth']; v = a[0]; v[3, 4, 0] = float('inf'); a[0] = v", "demo_1/obs/depth holds inf in row 0"},
      {"flat_depth", "g = f['data/demo_1/obs']; n = g['depth'].shape[0]; del g['depth']; g.create_dataset('depth', data=[0.5] * n, dtype='f4')",
       "demo_1/obs/depth is "},
      {"no_width", "g = f['data/demo_0']; n = g['actions'].shape[0]; del g['actions']; g.create_dataset('actions', shape=(n, 0), dtype='f4')",
       "demo_0/actions is "},
      // A demo's environment that does not parse, or whose seed is a float
      // (fuzz_dataset: a raw JSON exception, and a cast with undefined behaviour).
      {"bad_env", "f['data/demo_0'].attrs['env'] = '{\"task\": \"push-easy\", \"seed\": 0, \"index\": [1'", "demo_0's attribute 'env' is not JSON"},
      {"float_seed", "import json; a = f['data/demo_1'].attrs; e = json.loads(a['env']); e['seed'] = 1.5e30; a['env'] = json.dumps(e)",
       "demo_1's attribute 'env' is not an environment"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const auto file = dir / (std::string(c.name) + ".hdf5");
    std::filesystem::copy_file(good, file, std::filesystem::copy_options::overwrite_existing);
    const auto py = dir / (std::string(c.name) + ".py");
    std::ofstream(py) << "import h5py\nf = h5py.File('" << file.string() << "', 'r+')\n" << c.edit << "\nf.close()\n";
    ASSERT_EQ(std::system(("/usr/bin/python3 " + py.string()).c_str()), 0);
    const auto r = test::RunPacstudio("dataset validate " + file.string());
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.what), std::string::npos) << r.err;
  }
  // Depth stored N x H x W, without the trailing 1, is still depth.
  const auto flat3 = dir / "depth_rank3.hdf5";
  std::filesystem::copy_file(good, flat3, std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir / "depth_rank3.py") << "import h5py\nf = h5py.File('" << flat3.string()
                                        << "', 'r+')\ng = f['data/demo_0/obs']; v = g['depth'][()][..., 0]; del g['depth']; g.create_dataset('depth', data=v)\nf.close()\n";
  ASSERT_EQ(std::system(("/usr/bin/python3 " + (dir / "depth_rank3.py").string()).c_str()), 0);
  const auto rank3 = test::RunPacstudio("dataset validate " + flat3.string());
  EXPECT_EQ(rank3.exit_code, 0) << rank3.err;
  EXPECT_EQ(Dataset::Open(flat3).Read("demo_0").depth.front().data, Dataset::Open(good).Read("demo_0").depth.front().data);
  const auto r = test::RunPacstudio("train-prior --dataset '" + (dir / "nan_action.hdf5").string() + "' --out '" + (dir / "prior").string() + "' --epochs 1",
                                    "env -u DISPLAY");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("demo_0/actions holds nan in row 1"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "prior" / "prior.pt")) << "a checkpoint was written from NaN demos";
}

}  // namespace
// A file that sends HDF5 1.10's global-heap reader into an endless loop
// (found by fuzz_dataset): validation reads it isolated, so it comes back as
// a problem when the time limit passes, and train-prior refuses it the same way.
TEST(DatasetTest, AFileThatHangsHdf5IsAProblemNotAHang) {
  const std::filesystem::path file = std::filesystem::path(PACSTUDIO_TEST_SOURCE_DIR) / "datasets/files/hdf5_hangs.hdf5";
  ::setenv("PACSTUDIO_READ_TIMEOUT_S", "3", 1);
  const auto problems = ValidateDataset(file, true);
  ::unsetenv("PACSTUDIO_READ_TIMEOUT_S");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("hdf5_hangs.hdf5: reading it with the HDF5 library did not finish within 3 s"), std::string::npos) << problems[0];
  const auto out = test::OutputDir("dataset_hangs");
  const auto r = test::RunPacstudio("train-prior --dataset '" + file.string() + "' --out '" + (out / "p").string() + "'", "env PACSTUDIO_READ_TIMEOUT_S=3");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("hdf5_hangs.hdf5: reading it with the HDF5 library did not finish"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / "p" / "prior.pt"));
}

// The studio validates a dataset (a fork, then HDF5 in the child) while its
// recorder writes another one. HDF5 (thread-safe in Debian) holds one global
// lock; a fork while the recorder held it left the child waiting for it
// forever, and a valid file came back as "did not finish". Every
// validation here runs while another thread writes demo after demo.
TEST(DatasetTest, ValidatingWhileAnotherThreadWritesNeverWaitsForItsLock) {
  const auto file = Collect("validated.hdf5", "--task grasp --envs 0:1 --per-env 1");
  const DemoRecord demo = Dataset::Open(file).Read("demo_0");
  const auto written = test::OutputDir("dataset_written") / "written.hdf5";
  std::atomic<bool> stop{false};
  std::atomic<int> appended{0};
  std::thread writer([&] {
    Dataset d = Dataset::Create(written, nlohmann::json{{"task", "grasp"}});
    while (!stop) {
      d.Append(demo);
      ++appended;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // inside HDF5 most of the time, not all
    }
  });
  while (appended == 0) std::this_thread::yield();
  ::setenv("PACSTUDIO_READ_TIMEOUT_S", "30", 1);  // far above a read's few milliseconds
  for (int i = 0; i < 20; ++i) {
    const auto problems = ValidateDataset(file, true);
    EXPECT_TRUE(problems.empty()) << "validation " << i << " while " << appended << " demos were written: " << problems.front();
    if (!problems.empty()) break;
  }
  ::unsetenv("PACSTUDIO_READ_TIMEOUT_S");
  stop = true;
  writer.join();
  EXPECT_EQ(Dataset::Open(written).demos().size(), static_cast<std::size_t>(appended.load()));
}

}  // namespace pac
