// A build without MPI: one rank, its collectives the identity, and a refusal (InputError, exit 2)
// when a launcher started it as several ranks. Built against libpbf/mpi/ranks.cpp compiled
// without PBF_WITH_MPI, whatever the main build has.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>
#include <vector>

#include "pbf/errors.hpp"
#include "pbf/ranks.hpp"

TEST_CASE("a build without MPI started by mpirun as several ranks refuses with a message naming the cure",
          "[mpi]") {
  setenv("OMPI_COMM_WORLD_SIZE", "3", 1);
  int argc = 1;
  char name[] = "pbf";
  char* args[] = {name, nullptr};
  char** argv = args;
  try {
    pbf::start_ranks(argc, argv);
    FAIL("start_ranks accepted 3 ranks without MPI");
  } catch (const pbf::InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("3 MPI ranks") != std::string::npos);
    CHECK(what.find("built without MPI") != std::string::npos);
  }
  unsetenv("OMPI_COMM_WORLD_SIZE");
}

TEST_CASE("a build without MPI is one rank whose collectives give back their input", "[mpi]") {
  int argc = 1;
  char name[] = "pbf";
  char* args[] = {name, nullptr};
  char** argv = args;
  pbf::start_ranks(argc, argv);  // a plain start
  const pbf::Ranks& ranks = pbf::Ranks::world();
  CHECK_FALSE(pbf::ranks_available());
  CHECK(ranks.size() == 1);
  CHECK(ranks.rank() == 0);
  CHECK_FALSE(ranks.parallel());
  std::vector<std::uint64_t> sums{3, 4};
  ranks.sum(sums);
  CHECK(sums == std::vector<std::uint64_t>{3, 4});
  const std::vector<std::uint32_t> data{1, 2, 3, 4};
  std::vector<std::uint32_t> got(2);
  ranks.all_to_all(data.data(), {1}, {2}, got.data(), {2}, sizeof(std::uint32_t));
  CHECK(got == std::vector<std::uint32_t>{2, 3});
  std::vector<unsigned char> gathered;
  ranks.gather(data.data(), sizeof(std::uint32_t) * data.size(), gathered);
  CHECK(gathered.size() == 16);
}
