// The C API's one definition (probecal::core_c), built with -fno-exceptions
// -fno-rtti like the firmware that links it.
#include "probecal/core/c_api_impl.h"
