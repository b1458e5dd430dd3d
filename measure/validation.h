// validation.h - measuring a run (fluidsim accuracy, validate): all of metrics.h,
// accuracy_sweep.h, validations.h and reports.h.
#pragma once

#include "accuracy_sweep.h"
#include "metrics.h"
#include "reports.h"
#include "validations.h"
