// The parameter lists moved to the core headers (the bench loads the same fields).
#pragma once
#include "robust_grasp_primitive/core/controller_params.def.h"
