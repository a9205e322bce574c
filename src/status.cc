#include "probecal/status.h"

namespace probecal {

const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kParseError:
      return "parse error";
    case StatusCode::kIoError:
      return "i/o error";
    case StatusCode::kNumericalError:
      return "numerical error";
  }
  return "unknown";
}

}  // namespace probecal
