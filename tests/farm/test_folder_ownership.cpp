// The output folder is one run's at a time, and holds one version of one scene: a second run
// into a busy folder is refused naming the holder; pbf never overwrites the scene it runs nor
// files it did not write; frames of two versions of a scene never mix; a fresh shorter run
// removes the frames a longer one left.
#include <signal.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <map>
#include <string>
#include <vector>

#include "farm_scenes.hpp"
#include "pbf/io.hpp"
#include "pbf/run.hpp"
#include "pbf/scene.hpp"
#include "support/files.hpp"
#include "support/run_into.hpp"
#include "support/run_pbf.hpp"
#include "support/spawn_pbf.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

TEST_CASE("a second run into a busy folder exits 2 naming the holder, and a killed run releases it", "[farm][hardening][signal]") {
  const fs::path dir = fresh_dir("lock");
  std::ofstream(dir / "long.yaml") << kLongScene;
  const std::string scene = (dir / "long.yaml").string();
  const pid_t pid = spawn_pbf({"run", scene, "-o", (dir / "out").string()}, dir / "log.txt");
  wait_for_file(dir / "out/particles/long.0002.vtu", 60);
  const CommandResult second = run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(dir / "out") + " --frames 0:3");
  kill(pid, SIGKILL);
  wait_status(pid);
  INFO(second.output);
  CHECK(second.status == 2);
  CHECK(second.output.find("another pbf run") != std::string::npos);
  CHECK(second.output.find("pid " + std::to_string(pid)) != std::string::npos);
  // SIGKILL released the lock: the folder resumes.
  const CommandResult resumed =
      run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(dir / "out") + " --frames 0:3 --resume -q");
  INFO(resumed.output);
  CHECK(resumed.status == 0);
}

TEST_CASE("pbf never overwrites the scene it runs, nor deletes or overwrites files it did not write", "[farm][hardening]") {
  const fs::path dir = fresh_dir("own");
  SECTION("pbf run scene.yaml -o . in the scene's folder") {
    const std::string text = std::string("# my notes\n") + chunked_scene_text(40);
    std::ofstream(dir / "scene.yaml") << text;
    const CommandResult r = run_pbf("run " + shell_arg(dir / "scene.yaml") + " -o " + shell_arg(dir));
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("is the scene being run") != std::string::npos);
    CHECK(read_file(dir / "scene.yaml") == text);
    CHECK_FALSE(fs::exists(dir / "particles"));
  }
  SECTION("a user's files named like frames survive a fresh shorter run") {
    Scene scene = chunked_scene(40);
    scene.output.frames = 12;
    run_into(scene, dir);
    const std::map<std::string, std::string> users = {{"particles/chunked.0030.vtu", "my text\n"},
                                                      {"preview/chunked.0029.png", "not a png\n"},
                                                      {"surface/chunked.0050.vdb", "not a vdb\n"}};
    for (const auto& [path, text] : users) {
      fs::create_directories((dir / path).parent_path());
      std::ofstream(dir / path) << text;
    }
    scene.output.frames = 8;
    run_into(scene, dir);
    for (const auto& [path, text] : users) {
      INFO(path);
      CHECK(read_file(dir / path) == text);
    }
    CHECK_FALSE(fs::exists(dir / "particles/chunked.0009.vtu"));  // pbf's own stale frames do go
    CHECK(read_file(dir / "particles/chunked.pvd").find("chunked.0030.vtu") == std::string::npos);
  }
  SECTION("a user's file where a frame would go is refused, with exit 2") {
    fs::create_directories(dir / "out/particles");
    std::ofstream(dir / "out/particles/chunked.0003.vtu") << "my text\n";
    std::ofstream(dir / "chunked.yaml") << chunked_scene_text(40);
    const CommandResult r = run_pbf("run " + shell_arg(dir / "chunked.yaml") + " -o " + shell_arg(dir / "out") + " -q");
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("chunked.0003.vtu: is in the way") != std::string::npos);
    CHECK(read_file(dir / "out/particles/chunked.0003.vtu") == "my text\n");
    CHECK_FALSE(fs::exists(dir / "out/particles/chunked.0000.vtu"));
  }
}

TEST_CASE("a folder never mixes frames of two versions of a scene", "[farm][hardening]") {
  const fs::path dir = fresh_dir("mix");
  const Scene old_scene = chunked_scene(40);
  Scene new_scene = old_scene;
  new_scene.solver.viscosity = 0.2;

  SECTION("--frames --resume with changed physics is refused, naming the key") {
    run_into(old_scene, dir, FrameSpan{0, 20});
    std::ofstream(dir / "changed.yaml") << to_yaml(new_scene);
    const std::string vtu10 = read_file(dir / "particles/chunked.0010.vtu");
    const CommandResult r =
        run_pbf("run " + shell_arg(dir / "changed.yaml") + " -o " + shell_arg(dir) + " --frames 20:40 --resume -q");
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("solver.viscosity") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "particles/chunked.0021.vtu"));
    CHECK(read_file(dir / "particles/chunked.0010.vtu") == vtu10);
  }
  SECTION("a fresh run of a changed scene starts clean, so a stopped one leaves only its own frames") {
    run_into(old_scene, dir);
    std::atomic<bool> stop{false};
    RunOptions options;
    options.output_dir = dir;
    options.stop = &stop;
    std::vector<std::string> warnings;  // on_warning falls back to on_note
    options.on_note = [&](const std::string& m) { warnings.push_back(m); };
    options.on_frame = [&](const FrameReport& r) {
      if (r.frame == 8) stop = true;
    };
    CHECK_THROWS_AS(run_scene(new_scene, options), Interrupted);
    CHECK(any_contains(warnings, "starting clean"));
    const std::vector<int> frames = list_frames(dir / "particles", "chunked", "vtu");
    REQUIRE_FALSE(frames.empty());
    CHECK(frames.back() == 9);
    const std::string pvd = read_file(dir / "particles/chunked.pvd");
    CHECK(pvd.find("chunked.0009.vtu") != std::string::npos);
    CHECK(pvd.find("chunked.0010.vtu") == std::string::npos);
    CHECK(StatsTable::load(dir / "stats.csv").rows().back().frame == 9);
  }
}

TEST_CASE("a fresh shorter run removes the frames a longer earlier run left", "[farm]") {
  Scene scene = chunked_scene(20);
  const fs::path dir = fresh_dir("stale");
  run_into(scene, dir);
  scene.output.frames = 8;
  std::vector<std::string> notes;
  run_into(scene, dir, {}, false, &notes);
  CHECK(list_frames(dir / "particles", "chunked", "vtu").back() == 8);
  CHECK(list_frames(dir / "checkpoints", "chunked", "pbfck").back() == 8);
  CHECK(read_file(dir / "particles/chunked.pvd").find("chunked.0009.vtu") == std::string::npos);
  CHECK(StatsTable::load(dir / "stats.csv").rows().size() == 9);
  REQUIRE_FALSE(notes.empty());
  CHECK(notes.back().find("removed") != std::string::npos);
}
