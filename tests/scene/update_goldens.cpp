// pbf-update-goldens SOURCE_DIR: rewrites SOURCE_DIR/tests/golden/<scene>.csv for every scene in
// SOURCE_DIR/scenes, from this build. Run by scripts/dev/update-goldens.sh; never by the tests.
#include <cstdio>
#include <exception>

#include "golden.hpp"
#include "support/files.hpp"
#include "support/run_into.hpp"
#include "support/temp_dir.hpp"

int main(int argc, char** argv) {
  using namespace pbf;
  if (argc != 2) {
    std::fprintf(stderr, "usage: pbf-update-goldens SOURCE_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  try {
    for (const fs::path& file : test::yaml_files(root / "scenes")) {
      const Scene scene = test::coarse(load_scene(file.string()), test::kGoldenFrames);
      const fs::path dir = test::fresh_dir("goldens-" + scene.name);
      test::run_into(scene, dir);
      const fs::path golden = root / "tests/golden" / (scene.name + ".csv");
      test::write_golden(golden, StatsTable::load(dir / "stats.csv"));
      std::printf("wrote %s\n", golden.string().c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pbf-update-goldens: %s\n", e.what());
    return 1;
  }
  return 0;
}
