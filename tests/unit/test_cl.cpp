// The OpenCL layer: build logs that point at the real .cl file and line, errors by name,
// device selection, profiling labels.
#include <catch2/catch.hpp>

#include "cl_harness.hpp"
#include <sstream>

#include "pbf/cl.hpp"
#include "pbf/solver.hpp"
#include "solver/kernel_args.hpp"

using namespace pbf;

TEST_CASE("a kernel that does not compile reports the file and line of the error", "[cl]") {
  const std::vector<EmbeddedFile> files = {
      {"helpers.h", "#ifndef H\n#define H\ninline int twice(int x) { return 2 * x; }\n#endif\n"},
      {"broken.cl", "#include \"helpers.h\"\n__kernel void k(__global int* out) {\n  out[0] = twice(1);\n  out[1] = undefined_name;\n}\n"},
  };
  try {
    test::device().build_program(files);
    FAIL("the broken program compiled");
  } catch (const DeviceError& e) {
    INFO(e.what());
    CHECK(e.code() == CL_BUILD_PROGRAM_FAILURE);
    CHECK(std::string(e.what()).find("CL_BUILD_PROGRAM_FAILURE") != std::string::npos);
    // Line 4 of broken.cl, although helpers.h was expanded above it.
    CHECK(e.build_log().find("broken.cl:4:") != std::string::npos);
    CHECK(e.build_log().find("undefined_name") != std::string::npos);
  }
}

TEST_CASE("the embedded kernels assemble with #line markers and build", "[cl]") {
  const std::string source = assemble_program_source(embedded_kernels());
  CHECK(source.find("#line 1 \"solver.cl\"") != std::string::npos);
  CHECK(source.find("#line 1 \"pbf_shared.h\"") != std::string::npos);
  CHECK(source.find("#include \"") == std::string::npos);  // every include was expanded
  CHECK_NOTHROW(test::device().program());
}

TEST_CASE("OpenCL errors are reported by name", "[cl]") {
  CHECK(std::string(cl_error_name(CL_OUT_OF_RESOURCES)) == "CL_OUT_OF_RESOURCES");
  CHECK(std::string(cl_error_name(CL_INVALID_KERNEL_NAME)) == "CL_INVALID_KERNEL_NAME");
  CHECK(std::string(cl_error_name(-9999)) == "CL_UNKNOWN_ERROR");
  try {
    cl::Kernel(test::device().program(), "no_such_kernel");
    FAIL("created a kernel that does not exist");
  } catch (const cl::Error& e) {
    try {
      throw_device_error(e, "creating a kernel");
    } catch (const DeviceError& d) {
      CHECK(std::string(d.what()).find("CL_INVALID_KERNEL_NAME") != std::string::npos);
    }
  }
}

TEST_CASE("devices are listed with ids that --device accepts", "[cl]") {
  const std::vector<DeviceInfo> devices = list_devices();
  REQUIRE_FALSE(devices.empty());
  for (const DeviceInfo& d : devices) CHECK(choose_device(d.id).name == d.name);
  CHECK_THROWS_AS(choose_device("7:7"), InputError);
}

TEST_CASE("profiling labels each launch with its kernel's name", "[cl]") {
  ClContext cl({}, true);
  SolverKernels kernels(cl.program());
  KernelProfile profile;
  cl::Buffer params(cl.context(), CL_MEM_READ_WRITE, sizeof(PbfParams));
  PbfParams p{};  // zero particles: the kernel returns at once
  cl.queue().enqueueWriteBuffer(params, CL_TRUE, 0, sizeof p, &p);
  cl::Buffer a(cl.context(), CL_MEM_READ_WRITE, 64);
  const cl_float4 zero{{0, 0, 0, 0}};
  cl::Kernel& k = kernels.predict_positions(params, a, a, a, Solids{zero, zero, a, a});
  cl::Event event;
  cl.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(64), cl::NDRange(64), nullptr, &event);
  profile.record(k.getInfo<CL_KERNEL_FUNCTION_NAME>(), event);
  profile.collect();
  REQUIRE(profile.launches().count("predict_positions") == 1);
  CHECK(profile.seconds().at("predict_positions") >= 0);
}

TEST_CASE("every helper in kernels/ is static inline, which links under any OpenCL compiler", "[cl]") {
  // A bare C99 `inline` definition gives no external definition: a compiler that does not inline
  // a call (optimisation off, some GPU drivers) then fails to link the program.
  for (const EmbeddedFile& f : embedded_kernels()) {
    std::istringstream lines{std::string(f.text)};
    std::string line;
    int number = 0;
    while (std::getline(lines, line)) {
      ++number;
      const auto first = line.find_first_not_of(" \t");
      INFO(f.name << ":" << number << ": " << line);
      CHECK_FALSE((first != std::string::npos && line.compare(first, 7, "inline ") == 0));
    }
  }
}

TEST_CASE("work-group sizes respect each kernel's own limit and a required size", "[cl]") {
  ClContext& cl = test::device();
  const cl::Program program = cl.build_program({{"wg.cl",
                                                 "__kernel __attribute__((reqd_work_group_size(16, 1, 1)))\n"
                                                 "void fixed(__global int* out) { out[get_global_id(0)] = 1; }\n"
                                                 "__kernel void free_size(__global int* out) { out[get_global_id(0)] = 2; }\n"}});
  const cl::Kernel fixed(program, "fixed"), free_size(program, "free_size");
  const std::size_t own = free_size.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(cl.device());
  // A power of two within the wish, the device and the kernel.
  const std::size_t chosen = work_group_for({free_size}, cl.device(), 200);
  CHECK(chosen == std::min<std::size_t>(128, own));
  // The required size wins over the wish (a launch with any other size fails on every device).
  const std::size_t size = work_group_for({fixed, free_size}, cl.device(), 256);
  CHECK(size == 16);
  cl::Buffer out(cl.context(), CL_MEM_READ_WRITE, sizeof(int) * 64);
  cl::Kernel k = fixed;
  k.setArg(0, out);
  CHECK_NOTHROW(cl.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(64), cl::NDRange(size)));
  CHECK_THROWS_AS(cl.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(256), cl::NDRange(256)), cl::Error);
  cl.queue().finish();
}

namespace {

/// A device with memory to spare, so that only the checks under test can refuse.
DeviceInfo roomy_device() {
  DeviceInfo d;
  d.name = "roomy";
  d.global_memory = 1ull << 50;
  d.max_allocation = 1ull << 50;
  return d;
}

}  // namespace

TEST_CASE("the fit check refuses more neighbor slots than a 32-bit index reaches, at its key", "[cl][fit]") {
  const Scene scene = load_scene_from_string("solver:\n  particle_spacing: 0.01\n"
                                             "domain: {min: [0, 0, 0], max: [1, 1, 1]}\n"
                                             "fluid:\n  - box: {min: [0, 0, 0], max: [1, 1, 1]}\n",
                                             "slots.yaml");
  const std::uint32_t per_particle = derive_constants(scene).max_neighbors;
  const std::size_t most = (std::size_t{1} << 32) / per_particle;  // slots below 2^32
  CHECK_NOTHROW(check_fits_device(scene, most - 1, roomy_device()));
  try {
    check_fits_device(scene, most + 1, roomy_device());
    FAIL("2^32 neighbor slots accepted");
  } catch (const SceneError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("slots.yaml:2:21: solver.particle_spacing: expected fewer than 2^32 "
                                           "neighbor slots"));
  }
  // The memory refusal points at the same key.
  DeviceInfo small = roomy_device();
  small.global_memory = 1 << 20;
  try {
    check_fits_device(scene, 100000, small);
    FAIL("a scene larger than the device accepted");
  } catch (const SceneError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("slots.yaml:2:21: solver.particle_spacing: expected a scene that fits roomy"));
  }
}

TEST_CASE("the fit check refuses a scene whose float32 constants overflow, at the key to change", "[cl][fit]") {
  Scene scene = load_scene_from_string("solver:\n  kernel_radius: 0.04\n"
                                       "domain: {min: [0, 0, 0], max: [1, 1, 1]}\n"
                                       "fluid:\n  - box: {min: [0, 0, 0], max: [0.5, 0.5, 0.5]}\n",
                                       "tiny_h.yaml");
  scene.solver.particle_spacing = 1e-6;  // built in code: the loader refuses spacings below 1e-4
  scene.solver.kernel_radius = 2e-6;     // poly6 ~ 1 / h^9 overflows float32
  scene.domain.box.max = {1e-4, 1e-4, 1e-4};
  scene = resolve_solver_defaults(scene);
  try {
    check_fits_device(scene, 1000, roomy_device());
    FAIL("an infinite poly6 coefficient accepted");
  } catch (const SceneError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("tiny_h.yaml:2:18: solver.kernel_radius: expected a value that keeps the "
                                           "poly6 coefficient a finite, normal float32"));
  }
}
