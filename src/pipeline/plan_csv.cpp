// guide.csv and camera.csv (see plan_csv.h).
#include "tourgen/pipeline/plan_csv.h"

#include "tourgen/base/units.h"

#include <cmath>
#include <cstdio>

namespace tourgen {
namespace {

/// No "-0.0000" in the files: values that print as zero are zero.
double clean(double v, double unit = 5e-5) { return std::fabs(v) < unit ? 0.0 : v; }

}  // namespace

bool writeGuideCsv(const GuidePlan& plan, double floor_y, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "t,x,y,z,heading\n");
  for (const GuideSample& s : plan.samples) {
    double deg = degrees(s.heading_rad);
    if (std::fabs(deg) < 5e-7) deg = 0;
    std::fprintf(f, "%.3f,%.4f,%.4f,%.4f,%.3f\n", s.t_s, clean(s.u_m), clean(floor_y), clean(-s.v_m), deg);
  }
  const bool ok = std::ferror(f) == 0;
  return std::fclose(f) == 0 && ok;
}

bool writeCameraCsv(const CameraPlan& cam, const GuidePlan& guide, double floor_y, double cam_h, double look_h,
                    const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "t,x,y,z,look_x,look_y,look_z,l,alpha,beta\n");
  for (std::size_t k = 0; k < cam.steps.size(); ++k) {
    const CameraStep& s = cam.steps[k];
    const GuideSample& g = guide.samples[k];
    double alpha = degrees(s.alpha_rad), beta = degrees(s.beta_rad);
    if (std::fabs(alpha) < 5e-7) alpha = 0;
    if (std::fabs(beta) < 5e-7) beta = 0;
    // The look point, at the look-at height.
    double lu, lv;
    lookPoint(s.u_m, s.v_m, g.u_m, g.v_m, s.beta_rad, lu, lv);
    std::fprintf(f, "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f\n", g.t_s, clean(s.u_m), clean(floor_y + cam_h),
                 clean(-s.v_m), clean(lu), clean(floor_y + look_h), clean(-lv), s.l_m, alpha, beta);
  }
  const bool ok = std::ferror(f) == 0;
  return std::fclose(f) == 0 && ok;
}

}  // namespace tourgen
