#pragma once
// The training curves as plots: what the studio's Prior and Posterior
// sections draw live, and what the reports save as PNG figures.
#include <optional>
#include <vector>

#include "core/learn/prior.h"
#include "core/pacbayes/nes.h"
#include "core/pacbayes/plan.h"
#include "ui/plot.h"

namespace pac {

// The cVAE's reconstruction loss (training and validation) over epochs.
PlotSpec PriorLossPlot(const std::vector<EpochStats>& history, const std::string& task);
// The cVAE's KL term over epochs.
PlotSpec PriorKlPlot(const std::vector<EpochStats>& history);
// Over NES epochs: the training 1 - C_hat (of the cost NES minimises), the
// bound estimate 1 - (C_hat + sqrt(R)) and, from a certificate that
// verifies, the guaranteed success 1 - C_bound of the failure indicator.
PlotSpec PosteriorSuccessPlot(const std::vector<NesEpochStats>& history, std::optional<double> guaranteed_success,
                              std::optional<double> prior_test_success = {}, std::optional<double> posterior_test_success = {});
// KL(P || P0) over NES epochs.
PlotSpec PosteriorKlPlot(const std::vector<NesEpochStats>& history);
// The guarantee planner's curve: 1 - C_bound (success target) or C_bound
// (cost target) against log10 N, the target's level, and where the
// posterior's own N and the planner's answer lie (when given).
PlotSpec GuaranteePlanPlot(const std::vector<PlanPoint>& curve, const PlanTarget& target, std::optional<long long> current_n,
                           std::optional<long long> answer_n);

}  // namespace pac
