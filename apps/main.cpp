// pbf: the command-line driver. Sub-commands live in cmd_*.cpp; this file maps errors to exit
// codes: 0 success, 2 invalid input (arguments or scene), 1 anything else.
#include <chrono>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "pbf/cl.hpp"
#include "pbf/errors.hpp"
#include "pbf/preview.hpp"
#include "pbf/ranks.hpp"
#include "pbf/surface.hpp"

namespace {

std::string version_text() {
  return std::string("pbf ") + PBF_VERSION + " (" + PBF_BUILD_TYPE + " build, OpenCL C++ bindings targeting OpenCL " +
         std::to_string(CL_HPP_TARGET_OPENCL_VERSION / 100) + "." + std::to_string(CL_HPP_TARGET_OPENCL_VERSION / 10 % 10) +
         ", headers up to OpenCL " + std::to_string(CL_TARGET_OPENCL_VERSION / 100) + "." +
         std::to_string(CL_TARGET_OPENCL_VERSION / 10 % 10) + "; surfaces: " +
         (pbf::surface_available() ? "OpenVDB" : "unavailable") +
         ", previews: " + (pbf::preview_available() ? "OSMesa" : "unavailable") +
         ", MPI ranks: " + (pbf::ranks_available() ? "yes" : "no") + ")";
}

// Across MPI ranks, bad input is the same on every rank and rank 0 reports it: the others hold
// back a second, in which ending rank 0 ends them, and speak only where rank 0 did not (input
// only one node cannot read). Other errors are each rank's own: it says which rank it is.
void hold_back_input_error() {
  const pbf::Ranks& ranks = pbf::Ranks::world();
  if (ranks.parallel() && !ranks.root()) std::this_thread::sleep_for(std::chrono::seconds(3));
}

std::string rank_prefix() {
  const pbf::Ranks& ranks = pbf::Ranks::world();
  return ranks.parallel() && !ranks.root() ? "MPI rank " + std::to_string(ranks.rank()) + ": " : "";
}

int print_error(const std::string& message, int status) {
  std::cerr << "pbf: " << rank_prefix() << message << "\n";
  return status;
}

}  // namespace

int run_command(int argc, char** argv);

int main(int argc, char** argv) {
  // Under mpirun or srun, every rank runs this program; MPI ends with it whatever happens.
  try {
    pbf::start_ranks(argc, argv);
  } catch (const pbf::InputError& e) {
    return print_error(e.what(), 2);
  }
  const int status = run_command(argc, argv);
  // A rank ending with an error exits at once, without MPI_Finalize (which waits for every rank):
  // the launcher then ends the other ranks. Rank 0's success lets the others quit (they wait for
  // its word). A rank failing inside a collective step ends every rank: Solver::Impl::on_every_rank.
  if (status != 0) return status;
  pbf::Ranks::world().release_workers();
  pbf::finish_ranks();
  return status;
}

int run_command(int argc, char** argv) {
  CLI::App app{"pbf: Position Based Fluids (Macklin & Mueller 2013) on OpenCL.\n"
               "Simulates a YAML scene and writes VTK particles, OpenVDB surfaces and PNG previews per frame.\n"
               "Start with: pbf run scenes/dam_break.yaml   (outputs in out/dam_break/)",
               "pbf"};
  app.set_version_flag("--version", version_text());
  app.require_subcommand(1);
  app.fallthrough(false);

  pbf::app::Commands commands;
  pbf::app::add_run_command(app, commands);
  pbf::app::add_validate_command(app, commands);
  pbf::app::add_surface_command(app, commands);
  pbf::app::add_preview_command(app, commands);
  pbf::app::add_devices_command(app, commands);
  pbf::app::add_bench_command(app, commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  try {
    for (const pbf::app::Command& c : commands) {
      if (!c.sub->parsed()) continue;
      // The others would each do the whole job, into the same files.
      const std::string name = c.sub->get_name();
      if (pbf::Ranks::world().parallel() && name != "run")
        throw pbf::InputError("only `pbf run` runs across MPI ranks: start `pbf " + name + "` as one process" +
                              (name == "surface" || name == "preview"
                                   ? " (jobs on different --frames ranges split a folder's frames)"
                                   : ""));
      return c.run();
    }
    return print_error("no sub-command given (see pbf --help)", 2);
  } catch (const pbf::SceneError& e) {
    hold_back_input_error();
    std::cerr << e.what() << "\n";  // file:line:col first, as compilers print, so editors can jump to it
    return 2;
  } catch (const pbf::InputError& e) {
    hold_back_input_error();
    return print_error(e.what(), 2);
  } catch (const pbf::DeviceError& e) {
    return print_error(std::string("device error: ") + e.what(), 1);
  } catch (const pbf::DivergenceError& e) {
    return print_error(e.what(), 1);
  } catch (const pbf::IoError& e) {
    return print_error(std::string("I/O error: ") + e.what(), 1);
  } catch (const std::filesystem::filesystem_error& e) {
    return print_error(std::string("I/O error: ") + e.what(), 1);
  } catch (const std::exception& e) {
    return print_error(e.what(), 1);
  }
}
