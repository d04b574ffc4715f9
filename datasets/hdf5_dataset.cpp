#include "datasets/hdf5_dataset.h"

#include "core/util/atomic_file.h"
#include "core/util/isolated.h"
#include "core/util/json_read.h"
#include "core/util/rng.h"

#include <fcntl.h>
#include <hdf5.h>
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <functional>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <set>
#include <string>

namespace pac {
namespace {

// HDF5 handles closed on scope exit.
class H {
 public:
  H(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~H() {
    if (id_ >= 0) close_(id_);
  }
  H(const H&) = delete;
  H& operator=(const H&) = delete;
  H(H&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  H& operator=(H&&) = delete;
  operator hid_t() const { return id_; }  // NOLINT: used as the C API's handle
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// Debian's HDF5 is thread-safe through one global lock of its own. A fork
// (RunIsolated: ValidateDataset, a mesh import) while another thread is
// inside HDF5 (the studio's recorder writing a demo) gave a child in which
// that lock stays held by a thread that does not exist there: its first
// HDF5 call waited forever, and a valid file was "did not finish". So every
// HDF5 call of this file is made under one lock of ours, and a fork takes it
// first (pthread_atfork): at the moment of a fork no thread is inside HDF5.
// Recursive: a public function may call another one. A pthread mutex, not
// std::recursive_mutex: the child cannot unlock what the parent's thread
// locked (a recursive mutex is owned by a thread id, and the child's differs),
// so the child makes it anew, unlocked.
pthread_mutex_t hdf5_mutex = PTHREAD_RECURSIVE_MUTEX_INITIALIZER_NP;

void MakeHdf5MutexAnew() {
  pthread_mutexattr_t recursive;
  ::pthread_mutexattr_init(&recursive);
  ::pthread_mutexattr_settype(&recursive, PTHREAD_MUTEX_RECURSIVE);
  ::pthread_mutex_init(&hdf5_mutex, &recursive);
  ::pthread_mutexattr_destroy(&recursive);
}

class Hdf5Lock {
 public:
  Hdf5Lock() {
    static const int registered = ::pthread_atfork([] { ::pthread_mutex_lock(&hdf5_mutex); },
                                                   [] { ::pthread_mutex_unlock(&hdf5_mutex); }, MakeHdf5MutexAnew);
    (void)registered;
    ::pthread_mutex_lock(&hdf5_mutex);
  }
  ~Hdf5Lock() { ::pthread_mutex_unlock(&hdf5_mutex); }
  Hdf5Lock(const Hdf5Lock&) = delete;
  Hdf5Lock& operator=(const Hdf5Lock&) = delete;
};

void QuietHdf5() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });  // errors become our messages
}

[[noreturn]] void Fail(const std::filesystem::path& file, const std::string& what) {
  throw DatasetError("dataset " + file.string() + ": " + what);
}

void Check(herr_t r, const std::filesystem::path& file, const std::string& what) {
  if (r < 0) Fail(file, what);
}

// A creation property list (cls: H5P_FILE_CREATE, H5P_GROUP_CREATE or
// H5P_DATASET_CREATE) whose objects carry no modification times. HDF5
// stamps every object with the clock by default, so the same demos written
// twice made files whose bytes differed in the second they were written;
// a prior's checkpoint records the hash of its dataset's bytes, and a kept
// checkpoint then refused the demos its own collect line remade elsewhere.
H Untimed(hid_t cls) {
  H p(H5Pcreate(cls), H5Pclose);
  H5Pset_obj_track_times(p, false);
  return p;
}

void WriteStringAttr(hid_t obj, const char* name, const std::string& value, const std::filesystem::path& file) {
  H type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  H space(H5Screate(H5S_SCALAR), H5Sclose);
  if (H5Aexists(obj, name) > 0) H5Adelete(obj, name);
  H attr(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* p = value.c_str();
  Check(attr.ok() ? H5Awrite(attr, type, &p) : -1, file, std::string("cannot write attribute ") + name);
}

void WriteIntAttr(hid_t obj, const char* name, long long value, const std::filesystem::path& file) {
  H space(H5Screate(H5S_SCALAR), H5Sclose);
  if (H5Aexists(obj, name) > 0) H5Adelete(obj, name);
  H attr(H5Acreate2(obj, name, H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  Check(attr.ok() ? H5Awrite(attr, H5T_NATIVE_LLONG, &value) : -1, file, std::string("cannot write attribute ") + name);
}

// True if the attribute holds one value: H5Aread writes every element of its
// dataspace, and a crafted file's attribute of 10^6 elements would overflow
// the one value read here.
bool HoldsOneValue(hid_t attr) {
  H space(H5Aget_space(attr), H5Sclose);
  return space.ok() && H5Sget_simple_extent_npoints(space) == 1;
}

bool ReadStringAttr(hid_t obj, const char* name, std::string& out) {
  if (H5Aexists(obj, name) <= 0) return false;
  H attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || !HoldsOneValue(attr)) return false;
  H type(H5Aget_type(attr), H5Tclose);
  if (H5Tget_class(type) != H5T_STRING) return false;
  if (H5Tis_variable_str(type) > 0) {
    H mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(type));
    char* p = nullptr;
    if (H5Aread(attr, mem, &p) < 0 || p == nullptr) return false;
    out = p;
    H5free_memory(p);
  } else {
    const std::size_t n = H5Tget_size(type);
    if (n == 0 || n > (std::size_t{64} << 20)) return false;  // a string attribute of more than 64 MiB is not ours
    std::string s(n, '\0');
    if (H5Aread(attr, type, s.data()) < 0) return false;
    out = s.substr(0, s.find('\0'));
  }
  return true;
}

bool ReadIntAttr(hid_t obj, const char* name, long long& out) {
  if (H5Aexists(obj, name) <= 0) return false;
  H attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || !HoldsOneValue(attr)) return false;
  H type(H5Aget_type(attr), H5Tclose);
  if (H5Tget_class(type) != H5T_INTEGER) return false;
  return H5Aread(attr, H5T_NATIVE_LLONG, &out) >= 0;
}

// A demo's takeover step where it is flagged a correction; -1 otherwise.
int TakeoverStep(hid_t demo) {
  long long correction = 0, step = -1;
  if (!ReadIntAttr(demo, "correction", correction) || correction == 0 || !ReadIntAttr(demo, "takeover_step", step)) return -1;
  return static_cast<int>(std::clamp<long long>(step, -1, 1LL << 30));
}

// A dataset of `dims` from `data` (type: the file's and memory's), chunked per
// leading index when `chunk_frames` (images), deflated.
void WriteArray(hid_t group, const char* name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
                const void* data, bool chunk_frames, const std::filesystem::path& file) {
  H space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  H dcpl = Untimed(H5P_DATASET_CREATE);
  bool empty = false;
  for (const hsize_t d : dims) empty = empty || d == 0;
  if (!empty) {
    std::vector<hsize_t> chunk = dims;
    if (chunk_frames) {
      chunk[0] = 1;
    } else {
      chunk[0] = std::min<hsize_t>(dims[0], 1024);
    }
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    if (file_type == H5T_IEEE_F32LE) H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 4);
  }
  H set(H5Dcreate2(group, name, file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  Check(set.ok() ? (empty ? 0 : H5Dwrite(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data)) : -1, file,
        std::string("cannot write ") + name);
}

std::vector<hsize_t> Dims(hid_t set) {
  H space(H5Dget_space(set), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

// The most one array of a demo may claim (4 GiB): a file whose shapes claim
// more is refused before anything is allocated for it.
constexpr hsize_t kMaxArrayBytes = hsize_t{1} << 32;

// An array's shape as its reader needs it: `shape` lists the dimensions
// after the rows, each a fixed size or 0 for any positive one (depth: H, W
// and an optional trailing 1). Anything else is a DatasetError naming it.
template <typename T>
std::vector<T> ReadAll(hid_t group, const char* name, hid_t mem_type, std::vector<hsize_t>& dims,
                       const std::filesystem::path& file, const std::string& where, std::vector<hsize_t> shape = {},
                       bool optional_last_one = false) {
  H set(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
  if (!set.ok()) Fail(file, where + " has no dataset '" + name + "'");
  dims = Dims(set);
  if (optional_last_one && dims.size() == shape.size() + 1) dims.push_back(1);  // N x H x W, read as N x H x W x 1
  if (optional_last_one) shape.push_back(1);
  std::string expected = "N";
  for (const hsize_t d : shape) expected += d == 0 ? " x (any)" : " x " + std::to_string(d);
  std::string got;
  for (const hsize_t d : dims) got += (got.empty() ? "" : " x ") + std::to_string(d);
  bool ok = dims.size() == shape.size() + 1;
  for (std::size_t k = 0; ok && k < shape.size(); ++k) ok = shape[k] == 0 ? dims[k + 1] > 0 : dims[k + 1] == shape[k];
  if (!ok) Fail(file, where + "/" + name + " is " + (dims.empty() ? std::string("a scalar") : got) + ", not " + expected);
  hsize_t n = 1;
  for (const hsize_t d : dims) {
    if (d > 0 && n > kMaxArrayBytes / sizeof(T) / d) Fail(file, where + "/" + name + " claims " + got + " values: more than 4 GiB");
    n *= d;
  }
  std::vector<T> out(n);
  if (n > 0) Check(H5Dread(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), file, "cannot read " + where + "/" + name);
  if constexpr (std::is_floating_point_v<T>) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!std::isfinite(out[i])) {
        const std::size_t row_values = dims.empty() || dims[0] == 0 ? 1 : out.size() / dims[0];
        Fail(file, where + "/" + name + " holds " + std::to_string(out[i]) + " in row " + std::to_string(i / row_values) +
                       ": not a finite number (training and physics cannot take it)");
      }
    }
  }
  return out;
}

std::vector<float> Flatten(const std::vector<Eigen::VectorXf>& rows, std::size_t& width) {
  width = rows.empty() ? 0 : static_cast<std::size_t>(rows.front().size());
  std::vector<float> out;
  out.reserve(rows.size() * width);
  for (const auto& r : rows) out.insert(out.end(), r.data(), r.data() + r.size());
  return out;
}

std::vector<Eigen::VectorXf> Rows(const std::vector<float>& flat, const std::vector<hsize_t>& dims) {
  std::vector<Eigen::VectorXf> out;
  const std::size_t n = dims.empty() ? 0 : dims[0], w = dims.size() > 1 ? dims[1] : 1;
  for (std::size_t i = 0; i < n; ++i) out.emplace_back(Eigen::Map<const Eigen::VectorXf>(flat.data() + i * w, static_cast<Eigen::Index>(w)));
  return out;
}

int DemoNumber(const std::string& name) {
  if (name.rfind("demo_", 0) != 0) return -1;
  try {
    return std::stoi(name.substr(5));
  } catch (const std::exception&) {
    return -1;
  }
}

std::vector<std::string> GroupNames(hid_t group) {
  std::vector<std::string> names;
  H5G_info_t info{};
  if (H5Gget_info(group, &info) < 0) return names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t n = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n <= 0) continue;
    std::string s(static_cast<std::size_t>(n), '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), static_cast<std::size_t>(n) + 1, H5P_DEFAULT);
    names.push_back(s);
  }
  return names;
}

// Copies every attribute of `from` onto `to`, but those named in `skip`,
// whatever their type: a tool that rewrites a file keeps what it does not know.
void CopyAttributes(hid_t from, hid_t to, const std::vector<std::string>& skip, const std::filesystem::path& file) {
  struct Context {
    hid_t to;
    const std::vector<std::string>* skip;
    bool ok = true;
  } context{to, &skip};
  const auto copy = [](hid_t loc, const char* name, const H5A_info_t*, void* data) -> herr_t {
    auto& c = *static_cast<Context*>(data);
    if (std::find(c.skip->begin(), c.skip->end(), name) != c.skip->end()) return 0;
    H attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    H type(H5Aget_type(attr), H5Tclose);
    H space(H5Aget_space(attr), H5Sclose);
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    const std::size_t width = H5Tget_size(type);
    if (!attr.ok() || !type.ok() || n < 0 || width == 0) return (c.ok = false), 0;
    std::vector<unsigned char> buf(static_cast<std::size_t>(n) * width + 1);
    if (H5Aread(attr, type, buf.data()) < 0) return (c.ok = false), 0;
    H out(H5Acreate2(c.to, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!out.ok() || H5Awrite(out, type, buf.data()) < 0) c.ok = false;
    if (H5Tdetect_class(type, H5T_VLEN) > 0 || H5Tis_variable_str(type) > 0) H5Dvlen_reclaim(type, space, H5P_DEFAULT, buf.data());
    return 0;
  };
  if (H5Aiterate2(from, H5_INDEX_NAME, H5_ITER_INC, nullptr, copy, &context) < 0 || !context.ok) Fail(file, "cannot copy its attributes");
}

EnvSpec EnvFromJson(const nlohmann::json& j) {
  EnvSpec e;
  e.task = j.at("task").get<std::string>();
  e.seed = IntegerAt<std::uint64_t>(j, "seed");  // a float seed would be cast with undefined behaviour
  e.index = IntegerAt<std::int64_t>(j, "index");
  e.params = j.at("params");
  return e;
}

// A demo's JSON attribute `key` (its environment, its info): what does not
// parse, or does not describe an environment, is refused naming the file,
// the demo and the attribute (fuzz_dataset found a damaged 'env' escaping
// as a raw JSON exception).
nlohmann::json DemoJson(const std::filesystem::path& file, const std::string& demo, const char* key, const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    Fail(file, demo + "'s attribute '" + key + "' is not JSON: " + e.what());
  }
}

EnvSpec DemoEnv(const std::filesystem::path& file, const std::string& demo, const std::string& text) {
  try {
    return EnvFromJson(DemoJson(file, demo, "env", text));
  } catch (const nlohmann::json::exception& e) {
    Fail(file, demo + "'s attribute 'env' is not an environment: " + e.what());
  }
}

H OpenFile(const std::filesystem::path& file, unsigned flags) {
  QuietHdf5();
  if (!std::filesystem::exists(file)) Fail(file, "does not exist");
  if (H5Fis_hdf5(file.c_str()) <= 0) Fail(file, "is not an HDF5 file");
  H f(H5Fopen(file.c_str(), flags, H5P_DEFAULT), H5Fclose);
  if (!f.ok()) Fail(file, "cannot be opened as HDF5: truncated or damaged");
  return f;
}

// A 1-D dataset of fixed-length strings, as robomimic writes its masks.
void WriteNames(hid_t group, const std::string& name, const std::vector<std::string>& names, const std::filesystem::path& file) {
  std::size_t width = 1;
  for (const auto& n : names) width = std::max(width, n.size());
  std::vector<char> buf(names.size() * width, '\0');
  for (std::size_t i = 0; i < names.size(); ++i) std::copy(names[i].begin(), names[i].end(), buf.begin() + static_cast<std::ptrdiff_t>(i * width));
  H type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, width);
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  const hsize_t n = names.size();
  H space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (H5Lexists(group, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(group, name.c_str(), H5P_DEFAULT);
  H set(H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, Untimed(H5P_DATASET_CREATE), H5P_DEFAULT), H5Dclose);
  Check(set.ok() && (n == 0 || H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) >= 0) ? 0 : -1, file,
        "cannot write mask " + name);
}

std::vector<std::string> ReadNames(hid_t group, const std::string& name, const std::filesystem::path& file) {
  std::vector<std::string> out;
  if (H5Lexists(group, name.c_str(), H5P_DEFAULT) <= 0) return out;
  H set(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
  H type(H5Dget_type(set), H5Tclose);
  const auto dims = Dims(set);
  if (dims.size() != 1 || H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) > 0) return out;
  const std::size_t width = H5Tget_size(type);
  // A mask names demos ("demo_12345"): a crafted one of 10^9 entries or names
  // of a megabyte is refused before the buffer is made.
  if (width == 0 || width > 256 || dims[0] > 10'000'000) {
    Fail(file, "mask/" + name + " holds " + std::to_string(dims[0]) + " names of " + std::to_string(width) + " bytes (at most 10^7 of 256)");
  }
  std::vector<char> buf(dims[0] * width + 1, '\0');
  if (dims[0] > 0 && H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) return out;
  for (std::size_t i = 0; i < dims[0]; ++i) {
    const std::string s(buf.data() + i * width, width);
    out.push_back(s.substr(0, s.find('\0')));
  }
  return out;
}

}  // namespace

Dataset Dataset::Create(const std::filesystem::path& file, const nlohmann::json& env_args) {
  const Hdf5Lock lock;
  QuietHdf5();
  if (std::filesystem::exists(file)) Fail(file, "exists already (resume it, or remove it first)");
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  // Made whole under FILE.tmp, then linked as FILE: a process killed while
  // creating it leaves no FILE that is not HDF5 (a resumed collection would
  // refuse it), only a FILE.tmp that the next Create overwrites. link(), not
  // rename(), so that FILE made meanwhile by another process is not replaced
  // (what H5F_ACC_EXCL guaranteed when the file was created in place).
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    H f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, Untimed(H5P_FILE_CREATE), H5P_DEFAULT), H5Fclose);
    if (!f.ok()) Fail(file, "cannot be created");
    H data(H5Gcreate2(f, "data", H5P_DEFAULT, Untimed(H5P_GROUP_CREATE), H5P_DEFAULT), H5Gclose);
    WriteIntAttr(data, "total", 0, file);
    WriteStringAttr(data, "env_args", env_args.dump(), file);
    Check(H5Fflush(f, H5F_SCOPE_GLOBAL), file, "cannot flush");
  }
  FsyncPath(tmp);
  if (::link(tmp.c_str(), file.c_str()) != 0) {
    const int error = errno;
    std::filesystem::remove(tmp);
    Fail(file, error == EEXIST ? "exists already (resume it, or remove it first)" : "cannot be created: " + std::string(std::strerror(error)));
  }
  std::filesystem::remove(tmp);
  FsyncPath(file.has_parent_path() ? file.parent_path() : std::filesystem::path("."));  // the new name survives a power cut
  Dataset d;
  d.file_ = file;
  d.env_args_ = env_args;
  return d;
}

Dataset Dataset::Open(const std::filesystem::path& file) {
  const auto problems = ValidateDataset(file);  // not under the lock: it waits for a child
  if (!problems.empty()) throw DatasetError(problems.front());
  const Hdf5Lock lock;
  H f = OpenFile(file, H5F_ACC_RDONLY);
  H data(H5Gopen2(f, "data", H5P_DEFAULT), H5Gclose);
  Dataset d;
  d.file_ = file;
  std::string args;
  ReadStringAttr(data, "env_args", args);
  d.env_args_ = nlohmann::json::parse(args);
  std::vector<std::string> names = GroupNames(data);
  std::sort(names.begin(), names.end(), [](const auto& a, const auto& b) { return DemoNumber(a) < DemoNumber(b); });
  for (const auto& name : names) {
    const int k = DemoNumber(name);
    if (k < 0) continue;
    H g(H5Gopen2(data, name.c_str(), H5P_DEFAULT), H5Gclose);
    DemoSummary s;
    s.name = name;
    long long n = 0, demo = -1, success = 0;
    ReadIntAttr(g, "num_samples", n);
    ReadIntAttr(g, "demo", demo);
    ReadIntAttr(g, "success", success);
    s.takeover_step = TakeoverStep(g);
    std::string env;
    if (ReadStringAttr(g, "env", env)) s.env = DemoEnv(file, name, env);
    s.num_samples = static_cast<int>(n);
    s.demo = static_cast<int>(demo);
    s.success = success != 0;
    d.demos_.push_back(s);
    d.next_index_ = std::max(d.next_index_, k + 1);
  }
  return d;
}

int Dataset::total_samples() const {
  int n = 0;
  for (const auto& d : demos_) n += d.num_samples;
  return n;
}

void Dataset::Append(const DemoRecord& r) {
  const Hdf5Lock lock;
  const std::string name = "demo_" + std::to_string(next_index_);
  const auto n = static_cast<hsize_t>(r.num_samples());
  if (r.rewards.size() != n || r.states.size() != n) Fail(file_, name + ": actions, rewards and states differ in length");
  {
    // A kill between Create's link and its removal of FILE.tmp left the
    // same file under both names: the second name goes (only if it is the same file).
    std::error_code ec;
    const std::filesystem::path tmp = file_.string() + ".tmp";
    if (std::filesystem::exists(tmp, ec) && std::filesystem::equivalent(tmp, file_, ec)) std::filesystem::remove(tmp, ec);
    H f = OpenFile(file_, H5F_ACC_RDWR);
    H data(H5Gopen2(f, "data", H5P_DEFAULT), H5Gclose);
    H g(H5Gcreate2(data, name.c_str(), H5P_DEFAULT, Untimed(H5P_GROUP_CREATE), H5P_DEFAULT), H5Gclose);
    if (!g.ok()) Fail(file_, "cannot create " + name);
    std::size_t w = 0;
    const std::vector<float> actions = Flatten(r.actions, w);
    WriteArray(g, "actions", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {n, w}, actions.data(), false, file_);
    WriteArray(g, "rewards", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {n}, r.rewards.data(), false, file_);
    std::vector<std::uint8_t> dones(n, 0);
    if (n > 0) dones.back() = 1;
    WriteArray(g, "dones", H5T_STD_U8LE, H5T_NATIVE_UINT8, {n}, dones.data(), false, file_);
    const std::vector<float> states = Flatten(r.states, w);
    WriteArray(g, "states", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {n, w}, states.data(), false, file_);
    H obs(H5Gcreate2(g, "obs", H5P_DEFAULT, Untimed(H5P_GROUP_CREATE), H5P_DEFAULT), H5Gclose);
    if (!r.depth.empty()) {
      const auto h = static_cast<hsize_t>(r.depth.front().height), wd = static_cast<hsize_t>(r.depth.front().width);
      std::vector<float> all;
      all.reserve(r.depth.size() * h * wd);
      for (const auto& im : r.depth) all.insert(all.end(), im.data.begin(), im.data.end());
      WriteArray(obs, "depth", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {r.depth.size(), h, wd, 1}, all.data(), true, file_);
    }
    if (!r.rgb.empty()) {
      const auto h = static_cast<hsize_t>(r.rgb.front().height), wd = static_cast<hsize_t>(r.rgb.front().width);
      std::vector<std::uint8_t> all;
      all.reserve(r.rgb.size() * h * wd * 3);
      for (const auto& im : r.rgb) all.insert(all.end(), im.data.begin(), im.data.end());
      WriteArray(obs, "rgb", H5T_STD_U8LE, H5T_NATIVE_UINT8, {r.rgb.size(), h, wd, 3}, all.data(), true, file_);
    }
    if (!r.obs_state.empty()) {
      const std::vector<float> s = Flatten(r.obs_state, w);
      WriteArray(obs, "state", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {r.obs_state.size(), w}, s.data(), false, file_);
    }
    WriteIntAttr(g, "num_samples", static_cast<long long>(n), file_);
    WriteIntAttr(g, "demo", r.demo, file_);
    WriteIntAttr(g, "success", r.success ? 1 : 0, file_);
    WriteStringAttr(g, "env", nlohmann::json{{"task", r.env.task}, {"seed", r.env.seed}, {"index", r.env.index}, {"params", r.env.params}}.dump(), file_);
    WriteStringAttr(g, "info", r.info.dump(), file_);
    if (r.correction()) {
      WriteIntAttr(g, "correction", 1, file_);
      WriteIntAttr(g, "takeover_step", r.takeover_step, file_);
      WriteStringAttr(g, "policy", r.policy.dump(), file_);
    }
    WriteIntAttr(data, "total", total_samples() + static_cast<long long>(n), file_);
    Check(H5Fflush(f, H5F_SCOPE_GLOBAL), file_, "cannot flush");
  }
  FsyncPath(file_);
  demos_.push_back({name, r.env, r.demo, r.num_samples(), r.success, r.takeover_step});
  ++next_index_;
}

std::vector<std::string> Dataset::Mask(const std::string& name) const {
  const Hdf5Lock lock;
  H f = OpenFile(file_, H5F_ACC_RDONLY);
  if (H5Lexists(f, "mask", H5P_DEFAULT) <= 0) return {};
  H mask(H5Gopen2(f, "mask", H5P_DEFAULT), H5Gclose);
  return ReadNames(mask, name, file_);
}

void Dataset::SetMask(const std::string& name, const std::vector<std::string>& demos) {
  const Hdf5Lock lock;
  for (const auto& d : demos) {
    if (std::none_of(demos_.begin(), demos_.end(), [&](const DemoSummary& s) { return s.name == d; })) {
      Fail(file_, "mask " + name + " names '" + d + "', which is not a demo of the file");
    }
  }
  {
    H f = OpenFile(file_, H5F_ACC_RDWR);
    H mask(H5Lexists(f, "mask", H5P_DEFAULT) > 0 ? H5Gopen2(f, "mask", H5P_DEFAULT)
                                                 : H5Gcreate2(f, "mask", H5P_DEFAULT, Untimed(H5P_GROUP_CREATE), H5P_DEFAULT),
           H5Gclose);
    WriteNames(mask, name, demos, file_);
    Check(H5Fflush(f, H5F_SCOPE_GLOBAL), file_, "cannot flush");
  }
  FsyncPath(file_);
}

int Dataset::Delete(const std::vector<std::string>& names) {
  const Hdf5Lock lock;
  std::vector<DemoSummary> keep;
  for (const auto& d : demos_) {
    if (std::find(names.begin(), names.end(), d.name) == names.end()) keep.push_back(d);
  }
  for (const auto& n : names) {
    if (std::none_of(demos_.begin(), demos_.end(), [&](const DemoSummary& d) { return d.name == n; })) Fail(file_, "has no demo '" + n + "'");
  }
  const int removed = static_cast<int>(demos_.size() - keep.size());
  const std::filesystem::path tmp = file_.string() + ".compacting";
  std::filesystem::remove(tmp);
  {
    H src = OpenFile(file_, H5F_ACC_RDONLY);
    H dst(H5Fcreate(tmp.c_str(), H5F_ACC_EXCL, Untimed(H5P_FILE_CREATE), H5P_DEFAULT), H5Fclose);
    if (!dst.ok()) Fail(tmp, "cannot be created");
    // What this file holds beyond pacstudio's layout stays: the root's
    // attributes and objects, data's attributes, each demo's whole group.
    CopyAttributes(src, dst, {}, tmp);
    for (const auto& name : GroupNames(src)) {
      if (name != "data" && name != "mask") Check(H5Ocopy(src, name.c_str(), dst, name.c_str(), H5P_DEFAULT, H5P_DEFAULT), tmp, "cannot copy " + name);
    }
    H src_data(H5Gopen2(src, "data", H5P_DEFAULT), H5Gclose);
    H data(H5Gcreate2(dst, "data", H5P_DEFAULT, Untimed(H5P_GROUP_CREATE), H5P_DEFAULT), H5Gclose);
    CopyAttributes(src_data, data, {"env_args", "total"}, tmp);
    WriteStringAttr(data, "env_args", env_args_.dump(), tmp);
    long long total = 0;
    for (std::size_t k = 0; k < keep.size(); ++k) {
      const std::string to = "demo_" + std::to_string(k);
      Check(H5Ocopy(src, ("data/" + keep[k].name).c_str(), data, to.c_str(), H5P_DEFAULT, H5P_DEFAULT), tmp, "cannot copy " + keep[k].name);
      total += keep[k].num_samples;
      keep[k].name = to;
    }
    WriteIntAttr(data, "total", total, tmp);
    // Masks follow the demos' new names; deleted demos leave them.
    if (H5Lexists(src, "mask", H5P_DEFAULT) > 0) {
      std::map<std::string, std::string> renamed;
      std::size_t k = 0;
      for (const auto& d : demos_) {
        if (std::find(names.begin(), names.end(), d.name) == names.end()) renamed[d.name] = "demo_" + std::to_string(k++);
      }
      H src_mask(H5Gopen2(src, "mask", H5P_DEFAULT), H5Gclose);
      H dst_mask(H5Gcreate2(dst, "mask", H5P_DEFAULT, Untimed(H5P_GROUP_CREATE), H5P_DEFAULT), H5Gclose);
      for (const auto& key : GroupNames(src_mask)) {
        std::vector<std::string> kept;
        for (const auto& n : ReadNames(src_mask, key, file_)) {
          if (renamed.count(n) != 0) kept.push_back(renamed[n]);
        }
        WriteNames(dst_mask, key, kept, tmp);
      }
    }
    Check(H5Fflush(dst, H5F_SCOPE_GLOBAL), tmp, "cannot flush");
  }
  FsyncPath(tmp);
  MaybeKillBeforeRename(file_);
  std::filesystem::rename(tmp, file_);
  FsyncPath(file_.has_parent_path() ? file_.parent_path() : std::filesystem::path("."));
  demos_ = keep;
  next_index_ = static_cast<int>(keep.size());
  return removed;
}

DemoRecord Dataset::Read(const std::string& name) const {
  const Hdf5Lock lock;
  H f = OpenFile(file_, H5F_ACC_RDONLY);
  H g(H5Gopen2(f, ("data/" + name).c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) Fail(file_, "has no demo '" + name + "'");
  DemoRecord r;
  std::vector<hsize_t> dims;
  r.actions = Rows(ReadAll<float>(g, "actions", H5T_NATIVE_FLOAT, dims, file_, name, {0}), dims);
  r.rewards = ReadAll<float>(g, "rewards", H5T_NATIVE_FLOAT, dims, file_, name);
  r.states = Rows(ReadAll<float>(g, "states", H5T_NATIVE_FLOAT, dims, file_, name, {0}), dims);
  H obs(H5Gopen2(g, "obs", H5P_DEFAULT), H5Gclose);
  if (obs.ok() && H5Lexists(obs, "depth", H5P_DEFAULT) > 0) {
    const auto all = ReadAll<float>(obs, "depth", H5T_NATIVE_FLOAT, dims, file_, name + "/obs", {0, 0}, true);
    const std::size_t frame = dims[1] * dims[2];
    for (std::size_t i = 0; i < dims[0]; ++i) {
      DepthImage im;
      im.Resize(static_cast<int>(dims[2]), static_cast<int>(dims[1]));
      std::copy(all.begin() + static_cast<std::ptrdiff_t>(i * frame), all.begin() + static_cast<std::ptrdiff_t>((i + 1) * frame), im.data.begin());
      r.depth.push_back(std::move(im));
    }
  }
  if (obs.ok() && H5Lexists(obs, "rgb", H5P_DEFAULT) > 0) {
    const auto all = ReadAll<std::uint8_t>(obs, "rgb", H5T_NATIVE_UINT8, dims, file_, name + "/obs", {0, 0, 3});
    const std::size_t frame = dims[1] * dims[2] * 3;
    for (std::size_t i = 0; i < dims[0]; ++i) {
      RgbImage im;
      im.Resize(static_cast<int>(dims[2]), static_cast<int>(dims[1]));
      std::copy(all.begin() + static_cast<std::ptrdiff_t>(i * frame), all.begin() + static_cast<std::ptrdiff_t>((i + 1) * frame), im.data.begin());
      r.rgb.push_back(std::move(im));
    }
  }
  if (obs.ok() && H5Lexists(obs, "state", H5P_DEFAULT) > 0) {
    r.obs_state = Rows(ReadAll<float>(obs, "state", H5T_NATIVE_FLOAT, dims, file_, name + "/obs", {0}), dims);
  }
  long long demo = -1, success = 0;
  ReadIntAttr(g, "demo", demo);
  ReadIntAttr(g, "success", success);
  r.demo = static_cast<int>(demo);
  r.success = success != 0;
  std::string s;
  if (ReadStringAttr(g, "env", s)) r.env = DemoEnv(file_, name, s);
  if (ReadStringAttr(g, "info", s)) r.info = DemoJson(file_, name, "info", s);
  r.takeover_step = TakeoverStep(g);
  if (r.correction() && ReadStringAttr(g, "policy", s)) r.policy = DemoJson(file_, name, "policy", s);
  return r;
}

std::vector<std::string> ValidateDataset(const std::filesystem::path& file, bool contents) {
  const double limit_s = ReadTimeLimitSeconds();
  const IsolatedResult r = RunIsolated([&] { return nlohmann::json(ValidateDatasetInProcess(file, contents)).dump(); }, limit_s);
  if (r.status == IsolatedResult::Status::kOk) {
    try {
      return nlohmann::json::parse(r.bytes).get<std::vector<std::string>>();
    } catch (const nlohmann::json::exception&) {
    }
  }
  if (r.status == IsolatedResult::Status::kError) return {"dataset " + file.string() + ": " + r.bytes};
  return {"dataset " + file.string() + ": reading it with the HDF5 library " + DescribeFailure(r, limit_s) + ": the file is damaged"};
}

std::vector<std::string> ValidateDatasetInProcess(const std::filesystem::path& file, bool contents) {
  const Hdf5Lock lock;
  std::vector<std::string> problems;
  const auto problem = [&](const std::string& p) { problems.push_back("dataset " + file.string() + ": " + p); };
  try {
    H f = OpenFile(file, H5F_ACC_RDONLY);
    H data(H5Gopen2(f, "data", H5P_DEFAULT), H5Gclose);
    if (!data.ok()) {
      problem("has no group 'data' (not a robomimic-layout dataset)");
      return problems;
    }
    long long total = -1;
    std::string args;
    if (!ReadIntAttr(data, "total", total)) problem("data has no attribute 'total'");
    if (!ReadStringAttr(data, "env_args", args)) {
      problem("data has no attribute 'env_args'");
    } else if (!nlohmann::json::accept(args)) {
      problem("data's env_args is not JSON");
    }
    long long sum = 0;
    for (const auto& name : GroupNames(data)) {
      if (DemoNumber(name) < 0) continue;
      H g(H5Gopen2(data, name.c_str(), H5P_DEFAULT), H5Gclose);
      long long n = -1;
      if (!ReadIntAttr(g, "num_samples", n)) problem(name + " has no attribute 'num_samples'");
      sum += std::max(n, 0LL);
      long long correction = 0, takeover = -1;
      if (ReadIntAttr(g, "correction", correction) && correction != 0) {
        if (!ReadIntAttr(g, "takeover_step", takeover)) {
          problem(name + " is flagged a correction but has no attribute 'takeover_step'");
        } else if (takeover < 0 || takeover > n) {
          problem(name + "'s takeover_step " + std::to_string(takeover) + " is outside its " + std::to_string(n) + " samples");
        }
      }
      std::string env;
      if (ReadStringAttr(g, "env", env)) {
        try {
          (void)DemoEnv(file, name, env);
        } catch (const DatasetError& e) {
          problem(std::string(e.what()).substr(("dataset " + file.string() + ": ").size()));  // problem() names the file
        }
      }
      for (const char* key : {"actions", "rewards", "dones", "states"}) {
        if (H5Lexists(g, key, H5P_DEFAULT) <= 0) {
          problem(name + " has no '" + key + "'");
          continue;
        }
        H set(H5Dopen2(g, key, H5P_DEFAULT), H5Dclose);
        const auto dims = Dims(set);
        if (dims.empty() || static_cast<long long>(dims[0]) != n) {
          problem(name + "/" + key + " has " + (dims.empty() ? std::string("no rows") : std::to_string(dims[0]) + " rows") +
                  ", num_samples is " + std::to_string(n));
        }
      }
      if (H5Lexists(g, "obs", H5P_DEFAULT) > 0) {
        H obs(H5Gopen2(g, "obs", H5P_DEFAULT), H5Gclose);
        for (const auto& key : GroupNames(obs)) {
          H set(H5Dopen2(obs, key.c_str(), H5P_DEFAULT), H5Dclose);
          const auto dims = Dims(set);
          if (dims.empty() || static_cast<long long>(dims[0]) != n) problem(name + "/obs/" + key + " does not have num_samples rows");
        }
      }
    }
    if (H5Lexists(f, "mask", H5P_DEFAULT) > 0) {
      H mask(H5Gopen2(f, "mask", H5P_DEFAULT), H5Gclose);
      const auto demo_names = GroupNames(data);
      for (const auto& key : GroupNames(mask)) {
        for (const auto& n : ReadNames(mask, key, file)) {
          if (std::find(demo_names.begin(), demo_names.end(), n) == demo_names.end()) problem("mask/" + key + " names '" + n + "', which is not a demo");
        }
      }
    }
    if (total >= 0 && total != sum) problem("data's total is " + std::to_string(total) + " but the demos hold " + std::to_string(sum) + " samples");
  } catch (const DatasetError& e) {
    problems.push_back(e.what());
  }
  if (!contents || !problems.empty()) return problems;
  // Every demo read as training reads it: shapes, every value finite, every chunk decompressed.
  try {
    const Dataset d = Dataset::Open(file);
    for (const auto& demo : d.demos()) {
      try {
        d.Read(demo.name);
      } catch (const DatasetError& e) {
        problems.push_back(e.what());
      }
    }
  } catch (const DatasetError& e) {
    problems.push_back(e.what());
  }
  return problems;
}

std::string CorrectionFilterName(CorrectionFilter f) {
  switch (f) {
    case CorrectionFilter::kInclude: return "include";
    case CorrectionFilter::kExclude: return "exclude";
    case CorrectionFilter::kOnly: return "only";
  }
  return "include";
}

CorrectionFilter ParseCorrectionFilter(const std::string& word) {
  for (const auto f : {CorrectionFilter::kInclude, CorrectionFilter::kExclude, CorrectionFilter::kOnly}) {
    if (word == CorrectionFilterName(f)) return f;
  }
  throw UsageError("--corrections must be include, exclude or only (not '" + word + "')");
}

DemoSet ReadDemoSet(const std::filesystem::path& file, std::uint64_t split_seed, double valid_fraction, CorrectionFilter corrections) {
  // Read once isolated first: a damaged file that would send HDF5 into an
  // endless loop or a crash is refused here, naming itself and the demo.
  if (const auto problems = ValidateDataset(file, /*contents=*/true); !problems.empty()) {
    throw DatasetError(problems.front() + (problems.size() > 1 ? " (and " + std::to_string(problems.size() - 1) +
                                                                   " more problems: 'pacstudio dataset validate' lists them)"
                                                             : ""));
  }
  Dataset data = Dataset::Open(file);
  DemoSet set;
  set.name = file.string();
  set.env_args = data.env_args();
  // The demos split (the others, or the corrections alone with kOnly) and
  // the corrections that only train (kInclude).
  std::vector<std::string> names, extra_train, extra_valid, valid_names = data.Mask("valid"), train_names = data.Mask("train");
  const std::vector<std::string> valid_mask = valid_names;
  std::size_t n_corrections = 0;
  for (const auto& d : data.demos()) {
    n_corrections += d.correction() ? 1 : 0;
    if (d.correction() == (corrections == CorrectionFilter::kOnly)) {
      names.push_back(d.name);
    } else if (corrections == CorrectionFilter::kInclude) {
      // A correction the file's mask/valid names validates, as the user marked it.
      const bool marked_valid = std::find(valid_mask.begin(), valid_mask.end(), d.name) != valid_mask.end();
      (marked_valid ? extra_valid : extra_train).push_back(d.name);
    }
  }
  const auto kept = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  // A mask names demos of the file; only those this filter keeps count.
  std::erase_if(valid_names, [&](const std::string& n) { return !kept(n); });
  std::erase_if(train_names, [&](const std::string& n) { return !kept(n); });
  if (valid_names.empty() && names.size() >= 2) {
    Rng rng(DeriveSeed(split_seed, 0, HashString("prior-split")));
    std::vector<std::string> shuffled = names;
    for (std::size_t i = shuffled.size(); i > 1; --i) std::swap(shuffled[i - 1], shuffled[static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(i) - 1))]);
    const auto n_valid = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(valid_fraction * static_cast<double>(names.size()))));
    valid_names.assign(shuffled.begin(), shuffled.begin() + static_cast<std::ptrdiff_t>(n_valid));
  }
  if (train_names.empty()) {
    for (const auto& n : names) {
      if (std::find(valid_names.begin(), valid_names.end(), n) == valid_names.end()) train_names.push_back(n);
    }
  }
  if (train_names.empty()) train_names = names;  // one demo: it trains and validates
  if (valid_names.empty()) valid_names = train_names;
  train_names.insert(train_names.end(), extra_train.begin(), extra_train.end());
  valid_names.insert(valid_names.end(), extra_valid.begin(), extra_valid.end());
  if (valid_names.empty()) valid_names = train_names;  // corrections alone under kInclude
  for (const auto& n : train_names) set.train.push_back(data.Read(n));
  for (const auto& n : valid_names) set.valid.push_back(data.Read(n));
  std::set<std::uint64_t> seeds;
  for (const auto& d : data.demos()) seeds.insert(d.env.seed);
  set.source = {{"path", std::filesystem::absolute(file).string()}, {"hash", HashFile(file)}, {"demos", data.demos().size()},
                {"env_seeds", seeds}, {"train_demos", train_names.size()}, {"valid_demos", valid_names.size()}};
  // Only where the file has corrections: a file without any reads as before.
  if (n_corrections > 0) set.source["corrections"] = {{"filter", CorrectionFilterName(corrections)}, {"in_file", n_corrections}};
  return set;
}

}  // namespace pac
