// libFuzzer harness for the tour file's round trip (make fuzz; .ci/run), as meshoptimizer's
// codec fuzzer asserts decode(encode(x)) == x: any bytes that readTourFile takes, written by
// tourYaml and read again, give the same Tour field by field (tests/tour/tour_compare.h),
// and writing that again gives the same text. The model the inputs name (m.wrl) is made
// beside them, so the reader gets past the model's check; run.sh seeds with the
// repository's tours naming it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_input.h"
#include "tour/tour_compare.h"
#include "tourgen/tour/tour.h"
#include "tourgen/tour/tour_write.h"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "property broken: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool model = [] {
    std::ofstream(tourgen::fuzz::inputFolder() + "/m.wrl") << "#VRML V2.0 utf8\n";
    return true;
  }();
  (void)model;
  const std::string path = tourgen::fuzz::writeInput("yaml", data, size);
  if (path.empty()) return 0;
  tourgen::Diagnostics diag;
  const std::optional<tourgen::Tour> first = tourgen::readTourFile(path, diag);
  if (!first) {
    if (diag.errorCount() != 1) fail("bad input is exactly one error", "");
    return 0;
  }
  const std::string model_as_written = std::filesystem::absolute(first->model).string();  // the same file from anywhere
  const std::string yaml = tourgen::tourYaml(*first, model_as_written);
  const std::string again_path = tourgen::fuzz::inputFolder() + "/again.yaml";
  std::ofstream(again_path, std::ios::binary) << yaml;
  tourgen::Diagnostics again_diag;
  std::optional<tourgen::Tour> second = tourgen::readTourFile(again_path, again_diag);
  if (!second)
    fail("what tourYaml writes reads back", (again_diag.firstError() ? formatDiagnostic(*again_diag.firstError()) : "") +
                                                "\n" + yaml);
  // The name: tourYaml writes the Tour's (the first file's stem when it had none).
  if (first->name != second->name) fail("the name reads back", first->name + " / " + second->name);
  if (tourgen::tourYaml(*second, model_as_written) != yaml) fail("writing it again gives the same text", yaml);
  // A relative avatar is written as the Tour holds it (both files are in one folder):
  // compared as text, since compareTours compares existing files.
  tourgen::Tour a = *first, b = *second;
  if (a.render.avatar != "builtin" && a.render.avatar == b.render.avatar) a.render.avatar = b.render.avatar = "builtin";
  const tourgen::test::TourDiff d = tourgen::test::compareTours(a, b);
  if (!d.differ.empty()) fail("read -> write -> read gives the same Tour; differing:", d.list() + "\n" + yaml);
  return 0;
}
