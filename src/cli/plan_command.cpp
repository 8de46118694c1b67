// tourgen plan TOUR: the layouts, the guide's walk and the camera (tourgen/pipeline/pipeline.h).
#include <fstream>
#include <memory>

#include "commands.h"
#include "model_args.h"
#include "plan_output.h"
#include "tourgen/base/json_text.h"
#include "tourgen/base/output_folder.h"
#include "tourgen/base/safe_write.h"
#include "tourgen/base/timing.h"
#include "tourgen/pipeline/tour_setup.h"

namespace tourgen::cli {
namespace {

struct PlanOptions {
  std::string tour;
  PipelineOptions req;
  std::string out;
};

int runPlan(const PlanOptions& o) {
  PlannedTour t;
  if (const int status = exitStatusOf(readTour(o.tour, t), t.diag)) return status;
  if (!o.req.commands_file.empty()) t.inputs.push_back(o.req.commands_file);
  if (!o.req.guide_file.empty()) t.inputs.push_back(o.req.guide_file), t.recorded_guide = o.req.guide_file;
  if (!checkTourWork(*t.tour, o.req.planner, !o.req.guide_file.empty(), t.diag)) {  // before the model is loaded
    printError(t.diag, "");
    return kExitBadInput;
  }
  const std::string out = o.out.empty() ? "output/" + t.tour->name : o.out;
  if (const int status = checkOutput(t, out)) return status;
  if (const int status = exitStatusOf(planTour(o.req, t), t.diag)) return status;
  OutputFolder folder;
  nlohmann::json report;
  if (const int status = beginPlanOutput(t, out, folder, report)) return status;
  report["stage_times_s"]["total"] = secondsSince(t.t_all);  // the command's, reading the tour too
  std::string why;
  if (!writeFileAtomically(folder.file("report.json"), jsonText(report, 1) + "\n", why)) {
    t.diag.error(out, 0, why + "; is the disk full?");
    printError(t.diag, "");
    return kExitBadInput;
  }
  if (!folder.commit(t.diag)) {
    printError(t.diag, "");
    return kExitBadInput;
  }
  printPlanSummary(planSummary(t), out);
  return kExitOk;
}

}  // namespace

Run addPlanCommand(CLI::App& app) {
  auto opts = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan a tour: the layouts, the guide's walk and the camera that keeps it in view");
  cmd->add_option("TOUR", opts->tour, "Tour file (YAML, see tours/README.md)")->required();
  cmd->add_option("--out", opts->out, "Output folder (default output/<tour name>)");
  cmd->add_option("--planner", opts->req.planner, "Camera planner, overriding the tour's")
      ->check(CLI::IsMember({"best-first", "optimal", "reactive", "receding"}));
  cmd->add_option("--commands", opts->req.commands_file,
                  "A recorded drag to execute on the plan (CSV rows t,dl,dalpha: seconds, metres and degrees per "
                  "step), with the tour's online.mode (safe-path when none is given)");
  cmd->add_option("--guide", opts->req.guide_file,
                  "The guide's real motion, recorded (a CSV in guide.csv's format: t,x,y,z,heading), instead of "
                  "the planned walk; the camera plans on it (receding: without knowing it in advance)");
  cmd->add_flag("--embed-model", opts->req.embed_model,
                "Write the model's triangles into tour.wrl/tour.x3d instead of an Inline (always for models "
                "that are not VRML97)");
  CLI::Option* smoothing = cmd->add_flag("--smoothing,!--no-smoothing", opts->req.smoothing,
                "Smooth the camera's path (default, as the tour's camera.smoothing says; camera_raw.csv keeps "
                "the planner's steps); --no-smoothing writes the planner's steps as they are, e.g. to compare "
                "with the paper");
  CLI::Option* dm = cmd->add_flag("--distance-map,!--no-distance-map", opts->req.distance_map,
                "Build the paper's distance map first (default; conservative, so the plan is the same as without "
                "it, with far fewer exact tests)");
  cmd->footer(
      "Writes guide.csv (t,x,y,z,heading: world metres, heading in degrees counter-clockwise\n"
      "seen from above, 0 = +x, 90 = -z), camera.csv (t,x,y,z,look_x,look_y,look_z,l,alpha,beta:\n"
      "world metres, l in metres, alpha and beta in degrees), the layouts, map.svg/map.png with\n"
      "the stops, the guide's and the camera's paths and lines of sight, and report.json with the\n"
      "stage times and the planners' figures. Exit 3 when a stop cannot be reached or no camera\n"
      "path keeps the guide in view.\n\n"
      "Examples:\n"
      "  tourgen plan tours/factory-demo.yaml\n"
      "  tourgen plan tours/factory-demo.yaml --out /tmp/demo\n"
      "  tourgen plan tours/factory-demo.yaml --planner optimal");
  return [opts, smoothing, dm] {
    if (!givenAtMostOnce(smoothing, "--smoothing", "--no-smoothing") ||
        !givenAtMostOnce(dm, "--distance-map", "--no-distance-map"))
      return static_cast<int>(kExitBadInput);
    return runPlan(*opts);
  };
}

}  // namespace tourgen::cli
