// Regenerates the case-study data files: OUT_DIR/case-study-terrain.png (16-bit heightmap) and
// OUT_DIR/case-study-places.json. Usage: tstsim_generate_case_study OUT_DIR
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "world/case_study.h"

int main(int argc, char** argv) {
  using namespace tstsim::world;
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " OUT_DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  try {
    const Heightmap hm = generate_terrain(case_study_terrain_spec());
    hm.save_png16(dir + "/case-study-terrain.png", kCaseStudyHeightScale);
    nlohmann::json j = places_to_json(case_study_places());
    std::ofstream out(dir + "/case-study-places.json");
    out << j.dump(2) << '\n';
    if (!out) throw tstsim::InputError(dir, "cannot write case-study-places.json");
    std::cout << "wrote " << dir << "/case-study-terrain.png (" << hm.width() << "x" << hm.height()
              << ", heights " << hm.min_height() << ".." << hm.max_height()
              << " m) and case-study-places.json\n";
  } catch (const tstsim::InputError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }
  return 0;
}
