#pragma once
// bench_command.cpp's view of the tour setup until `bench paper` runs on the pipeline
// library (then this file goes).
#include "model_args.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen::cli {

inline ModelArgs modelArgsOf(const Tour& t) {
  ModelArgs ma;
  ma.up = t.up;
  ma.units = t.units_m;
  return ma;
}

}  // namespace tourgen::cli
