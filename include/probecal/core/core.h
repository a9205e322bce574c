// The firmware-safe core in one include: probe models, apply, status.
// Eigen only; header-only; no heap, no exceptions, no RTTI.
#ifndef PROBECAL_CORE_CORE_H_
#define PROBECAL_CORE_CORE_H_

#include "probecal/core/apply.h"
#include "probecal/core/ensure.h"
#include "probecal/core/probe_model.h"
#include "probecal/core/types.h"

#endif  // PROBECAL_CORE_CORE_H_
