// The registration of the reference strategies: which type serves which configuration.
#include "exorehab/control/online_planning.hpp"
#include "exorehab/control/reference_strategy.hpp"
#include "exorehab/control/time_rescaling.hpp"
#include "exorehab/control/transfer_references.hpp"

namespace exorehab::control {

std::unique_ptr<ReferenceStrategy> makeSingleSupportReference(const WalkControllerConfig& config,
                                                              const WalkReference& nominal) {
  switch (config.strategy) {
    case Strategy::time_rescaling:
      return std::make_unique<TimeRescalingReference>(config, nominal);
    case Strategy::online_planning:
      return std::make_unique<OnlinePlanningReference>(config, nominal);
  }
  return std::make_unique<OnlinePlanningReference>(config, nominal);
}

std::unique_ptr<ReferenceStrategy> makeDoubleSupportReference(const WalkControllerConfig& config,
                                                              const WalkReference& nominal) {
  if (config.strategy == Strategy::online_planning &&
      config.double_support == DoubleSupportReference::planned) {
    return std::make_unique<PlannedTransfer>(config, nominal);
  }
  return std::make_unique<MovedNominalTransfer>(nominal);
}

std::unique_ptr<ReferenceStrategy> makeStopReference(const WalkControllerConfig& config,
                                                     const WalkReference& nominal) {
  return std::make_unique<PlannedTransfer>(config, nominal, PlannedTransfer::Goal::rest);
}

}  // namespace exorehab::control
