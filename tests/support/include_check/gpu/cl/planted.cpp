// A planted violation for GpuIncludeCheck.APlantedReferenceIncludeFails: the check
// (gpu/cmake/check_includes.cmake) must refuse this folder. Never compiled.
#include "common/grid.h"
#include "reference/lbm/simulation.h"
