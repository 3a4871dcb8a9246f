#include "world/case_study.h"

namespace tstsim::world {

TerrainGenSpec case_study_terrain_spec() {
  TerrainGenSpec s;
  s.width = kCaseStudyPixels;
  s.height = kCaseStudyPixels;
  s.metres_per_pixel = kCaseStudyMetresPerPixel;
  s.seed = 20041226;
  s.base_m = 5.0;
  s.noise_amplitude_m = 30.0;
  s.noise_wavelength_m = 900.0;
  s.octaves = 5;
  s.hills = {
      // The ridge between the depot and the survivors, in two parts with a pass near y = 1500.
      {{1250, 150}, {1400, 1250}, 230.0, 120.0},
      {{1480, 1750}, {1650, 3000}, 230.0, 120.0},
      // The hill in front of the far survivor S5.
      {{3100, 3000}, {3100, 3000}, 280.0, 200.0},
      // Softer hills.
      {{700, 2600}, {700, 2600}, 140.0, 250.0},
      {{2900, 1100}, {3300, 900}, 90.0, 150.0},
  };
  return s;
}

HeightmapSpec case_study_heightmap_spec() {
  HeightmapSpec h;
  h.metres_per_pixel = kCaseStudyMetresPerPixel;
  h.height_scale = kCaseStudyHeightScale;
  h.height_offset = 0.0;
  h.origin = {0.0, 0.0};
  return h;
}

Places case_study_places(const Terrain* terrain) {
  Places p;
  auto point = [&](const char* name, PlaceKind kind, double x, double y) {
    p.add(Place{name, kind, {x, y, 0.0}, {}}, "case_study_places");
  };
  point("depot", PlaceKind::kDepot, 600, 700);
  point("carrier-start", PlaceKind::kCarrierStart, 720, 860);
  point("carrier-dest", PlaceKind::kOther, 2250, 1750);
  point("S1", PlaceKind::kSurvivor, 2050, 1950);
  point("S2", PlaceKind::kSurvivor, 2500, 2000);
  point("S3", PlaceKind::kSurvivor, 2450, 1500);
  point("S4", PlaceKind::kSurvivor, 2100, 1450);
  point("S5", PlaceKind::kSurvivor, 3700, 3650);
  point("S6", PlaceKind::kSurvivor, 2650, 2350);
  point("S7", PlaceKind::kSurvivor, 1900, 2250);
  point("S8", PlaceKind::kSurvivor, 2750, 1250);
  point("S9", PlaceKind::kSurvivor, 3300, 2200);
  point("OP1", PlaceKind::kOperator, 450, 450);
  point("OP2", PlaceKind::kOperator, 2000, 3700);
  point("P1-start", PlaceKind::kStart, 550, 560);
  point("P2-start", PlaceKind::kStart, 820, 520);
  point("P3-start", PlaceKind::kStart, 1900, 3500);
  point("P4-start", PlaceKind::kStart, 2300, 3550);
  p.add(Place{"A1", PlaceKind::kArea, {}, {{1900, 2900}, {2800, 2900}, {2800, 3400}, {1900, 3400}}},
        "case_study_places");
  p.add(Place{"A2", PlaceKind::kArea, {}, {{2800, 500}, {3700, 500}, {3700, 800}, {2800, 900}}},
        "case_study_places");
  if (terrain != nullptr) p.set_ground_heights(*terrain);
  return p;
}

Terrain load_case_study_terrain(const std::string& png_path) {
  return Terrain::from_heightmap(Heightmap::load(png_path, case_study_heightmap_spec()),
                                 kCaseStudyVoxel);
}

}  // namespace tstsim::world
