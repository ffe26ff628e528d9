// TypeObject registration lives in its own translation unit: the generated
// *TypeObject.h headers pull in a global `using namespace
// eprosima::fastrtps::types`, whose templated operator== on ReturnCode_t makes
// Eigen's enum comparisons ambiguous under C++20 in any file that sees both.
#include "EstimateTypeObject.h"
#include "HeaderTypeObject.h"
#include "InverterCommandTypeObject.h"
#include "LoadCommandTypeObject.h"
#include "MeasurementsTypeObject.h"
#include "PlantTruthTypeObject.h"
#include "ReferenceTypeObject.h"
#include "StatusTypeObject.h"
#include "TelemetryTypeObject.h"

namespace drivebench::dds {

void register_type_objects() {
  static const bool once = [] {
    registerHeaderTypes();
    registerMeasurementsTypes();
    registerPlantTruthTypes();
    registerEstimateTypes();
    registerInverterCommandTypes();
    registerLoadCommandTypes();
    registerReferenceTypes();
    registerStatusTypes();
    registerTelemetryTypes();
    return true;
  }();
  (void)once;
}

}  // namespace drivebench::dds
