// export: a certified posterior as files another program loads without
// pacstudio: the decoder as TorchScript (policy.pt), the posterior over its
// latent (posterior.json), the certificate, and an example (example.json):
// a stored observation of the prior's dataset, a latent, and the action
// pacstudio computes for them, for a reader to check its own loading against.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "app/verbs.h"
#include "core/learn/posterior.h"
#include "core/learn/prior.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/version.h"
#include "datasets/hdf5_dataset.h"
#include "datasets/image_io.h"

namespace pac {
namespace {

std::vector<double> Vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

int RunPolicyExportVerb(const PolicyExportVerbOptions& o) {
  TrainedPosterior p;
  p = LoadTrainedPosterior(o.posterior);
  const CertificateCheck check = CheckCertificate(o.posterior);
  if (!check.ok) {
    throw UsageError("export: " + o.posterior + " has no certificate of this posterior (" + check.Summary() +
                     "): a policy travels with its guarantee; run 'pacstudio bound --posterior " + o.posterior + " --samples M' first");
  }
  const PriorPolicy prior = PriorPolicy::Load(p.prior);
  const std::filesystem::path out(o.out);
  EnsureWritableDir(out.string());
  prior.ExportTorchScript(out / "policy.pt", p.mu, p.log_var);
  WriteJsonAtomically(out / "posterior.json", {{"format", "pacstudio-exported-policy-1"},
                                               {"software", {{"name", "pacstudio"}, {"version", SoftwareVersion()}}},
                                               {"task", p.task},
                                               {"latent_dim", p.mu.size()},
                                               {"mu", Vec(p.mu)},
                                               {"log_var", Vec(p.log_var)},
                                               {"posterior_epoch", p.epoch},
                                               {"posterior_hash", p.hash},
                                               {"kl", p.kl},
                                               {"prior", prior.metadata().at("arch")},
                                               {"observation_keys", "a Dict[str, Tensor] of the dataset's obs: depth (H x W [x 1], metres), "
                                                                    "rgb (H x W x 3, uint8), state; those the task observes"}});
  WriteJsonAtomically(out / "certificate.json", check.certificate->ToJson());
  // The example: the first stored observation of the prior's own dataset.
  const std::filesystem::path dataset = prior.metadata().at("dataset").value("path", std::string());
  std::string example = "no example: the prior's dataset " + dataset.string() + " is not there";
  if (std::filesystem::exists(dataset)) {
    const Dataset data = Dataset::Open(dataset);
    if (!data.demos().empty()) {
      const std::string demo = data.demos().front().name;
      const DemoRecord r = data.Read(demo);
      Observation obs;
      if (!r.depth.empty()) obs.depth = r.depth.front();
      if (!r.rgb.empty()) obs.rgb = r.rgb.front();
      if (!r.obs_state.empty()) obs.state = r.obs_state.front().cast<double>();
      const Eigen::VectorXd eps = EpisodeLatent(kTestStream, 0, static_cast<int>(p.mu.size()));
      const Eigen::VectorXd z = p.mu + (0.5 * p.log_var.array()).exp().matrix().cwiseProduct(eps);
      const Eigen::VectorXd action = prior.Act(obs, z);
      WriteJsonAtomically(out / "example.json", {{"dataset", std::filesystem::absolute(dataset).string()},
                                                 {"demo", demo},
                                                 {"step", 0},
                                                 {"eps", Vec(eps)},
                                                 {"z", Vec(z)},
                                                 {"action", Vec(action)}});
      example = "example.json: " + demo + " step 0 of " + dataset.string();
    }
  }
  std::printf("%s: policy.pt (TorchScript: forward(observation, z), sample_z(eps)), posterior.json, certificate.json (guaranteed success %.4f); %s\n",
              out.c_str(), check.certificate->guaranteed_success(), example.c_str());
  return 0;
}

}  // namespace pac
