// WristCompass: the whole public API in one include.
//   #include <wristcompass/wristcompass.h>
// CMake: find_package(WristCompass) and link WristCompass::wristcompass;
// pkg-config: `pkg-config --cflags --libs wristcompass`. Conventions (camera
// axes, units, quaternions, a_R_b) are written once, in geometry.h.
#pragma once

#include "wristcompass/ablate.h"
#include "wristcompass/batch.h"
#include "wristcompass/csv.h"
#include "wristcompass/eval.h"
#include "wristcompass/features.h"
#include "wristcompass/formats.h"
#include "wristcompass/geometry.h"
#include "wristcompass/label.h"
#include "wristcompass/model.h"
#include "wristcompass/motion.h"
#include "wristcompass/pipeline.h"
#include "wristcompass/report.h"
#include "wristcompass/resample.h"
#include "wristcompass/sequence.h"
#include "wristcompass/simulate.h"
#include "wristcompass/splits.h"
#include "wristcompass/version.h"
#include "wristcompass/vision.h"
