// Names of the calibration enums (calibration.h), apart from the solver: the
// file readers and writers use them without linking Ceres (the fuzz targets,
// fuzz/CMakeLists.txt).
#include <algorithm>
#include <iterator>
#include <string>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"

namespace probecal {

bool ParseLossType(const std::string& name, LossType* loss) {
  if (name == "none") {
    *loss = LossType::kNone;
  } else if (name == "huber") {
    *loss = LossType::kHuber;
  } else if (name == "cauchy") {
    *loss = LossType::kCauchy;
  } else {
    return false;
  }
  return true;
}

const char* LossTypeName(LossType loss) {
  switch (loss) {
    case LossType::kNone:
      return "none";
    case LossType::kHuber:
      return "huber";
    case LossType::kCauchy:
      return "cauchy";
  }
  return "unknown";
}

bool ParseModelType(const std::string& name, core::ModelType* model) {
  const core::ModelType models[] = {core::ModelType::kPaper5,
                                    core::ModelType::kRigid,
                                    core::ModelType::kLinear,
                                    core::ModelType::kQuadratic};
  const auto* found = std::find_if(
      std::begin(models), std::end(models),
      [&](core::ModelType m) { return name == core::ModelName(m); });
  if (found == std::end(models)) return false;
  *model = *found;
  return true;
}

bool ParseOrientationModel(const std::string& name, OrientationModel* model) {
  const OrientationModel models[] = {OrientationModel::kOffset,
                                     OrientationModel::kFrame,
                                     OrientationModel::kTip};
  const auto* found = std::find_if(
      std::begin(models), std::end(models),
      [&](OrientationModel m) { return name == OrientationModelName(m); });
  if (found == std::end(models)) return false;
  *model = *found;
  return true;
}

const char* OrientationModelName(OrientationModel model) {
  switch (model) {
    case OrientationModel::kOffset:
      return "offset";
    case OrientationModel::kFrame:
      return "frame";
    case OrientationModel::kTip:
      return "tip";
  }
  return "unknown";
}

bool ParseSolverType(const std::string& name, SolverType* solver) {
  if (name == "ceres") {
    *solver = SolverType::kCeres;
  } else if (name == "simplex-ga") {
    *solver = SolverType::kSimplexGa;
  } else {
    return false;
  }
  return true;
}

const char* SolverTypeName(SolverType solver) {
  return solver == SolverType::kCeres ? "ceres" : "simplex-ga";
}

bool ParseProgressiveOrder(const std::string& name, ProgressiveOrder* order) {
  if (name == "none") {
    *order = ProgressiveOrder::kNone;
  } else if (name == "paper") {
    *order = ProgressiveOrder::kPaper;
  } else if (name == "spread") {
    *order = ProgressiveOrder::kSpread;
  } else {
    return false;
  }
  return true;
}

const char* ProgressiveOrderName(ProgressiveOrder order) {
  switch (order) {
    case ProgressiveOrder::kNone:
      return "none";
    case ProgressiveOrder::kPaper:
      return "paper";
    case ProgressiveOrder::kSpread:
      return "spread";
  }
  return "unknown";
}

const char* StartKindName(StartKind start) {
  switch (start) {
    case StartKind::kIdentity:
      return "identity";
    case StartKind::kUser:
      return "user";
    case StartKind::kClosedForm:
      return "closed-form";
  }
  return "unknown";
}

const char* TerminationTypeName(TerminationType type) {
  switch (type) {
    case TerminationType::kConvergence:
      return "CONVERGENCE";
    case TerminationType::kNoConvergence:
      return "NO_CONVERGENCE";
    case TerminationType::kFailure:
      return "FAILURE";
  }
  return "UNKNOWN";
}

}  // namespace probecal
