// Every solver kernel against the scalar double-precision reference (reference.cpp), on
// fixed-seed random inputs; the neighbor grid against brute force.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <set>

#include "cl_harness.hpp"
#include "pbf/prefix_sum.hpp"
#include "pbf/solver.hpp"

using namespace pbf;
using namespace pbf::test;
using reference::V3;

namespace {

Scene unresolved_test_scene() {
  Scene s;
  s.name = "kernels";
  s.domain.box = {{0, 0, 0}, {0.6, 0.5, 0.4}};
  s.solver.particle_spacing = 0.05;
  s.solver.kernel_radius = 0.1;
  s.solver.vorticity = 0.05;
  s.solver.viscosity = 0.1;
  Collider box;
  box.box = {{0.3, 0.0, 0.1}, {0.4, 0.2, 0.3}};
  Collider ball;
  ball.shape = Collider::Shape::Sphere;
  ball.sphere = {{0.15, 0.35, 0.2}, 0.06};
  s.colliders = {box, ball};
  return s;
}

constexpr double kTestDt = 1.0 / 120;

// The reference's own constants, from the scene's settings as a user writes them (relaxation
// unset): nothing is taken from the host's make_params.
reference::Constants reference_constants(const Scene& s) {
  const SolverSettings& v = s.solver;
  return reference::make_constants(v.particle_spacing, v.kernel_radius, v.rest_density, v.artificial_pressure.k,
                                   static_cast<int>(v.artificial_pressure.n), v.artificial_pressure.dq, v.relaxation,
                                   v.viscosity, v.vorticity, kTestDt);
}

struct Fixture {
  Scene scene = resolve_solver_defaults(unresolved_test_scene());
  SolverConstants constants = derive_constants(scene);
  reference::Constants ref = reference_constants(unresolved_test_scene());
  std::vector<V3> x;
  PbfParams params;
  reference::Walls walls{{0, 0, 0}, {0.6, 0.5, 0.4}};
  cl_float4 box_min{{0, 0, 0, 0}}, box_max{{0.6f, 0.5f, 0.4f, 0}};

  /// The domain's walls and the colliders at rest (no distance grids), as the collision kernels take them.
  Solids resting_solids() const {
    return {box_min, box_max, upload(collider_poses(scene, 0.0)), upload(std::vector<float>(1))};
  }

  explicit Fixture(std::size_t n, unsigned seed = 7)
      : x(random_points(n, {0, 0, 0}, {0.6, 0.5, 0.4}, seed)),
        params(make_params(scene, constants, static_cast<std::uint32_t>(n))) {
    params.dt = static_cast<float>(kTestDt);
    params.inv_dt = static_cast<float>(1 / kTestDt);
  }
};

// |a - b| <= rel * |b| + abs_scale * 1e-4: relative, with an absolute floor tied to the data's scale.
bool close(double a, double b, double scale, double rel = 1e-4) {
  return std::abs(a - b) <= rel * std::abs(b) + 1e-4 * scale;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Root mean square of the components: an absolute floor that close pairs' outliers cannot inflate.
double rms(const std::vector<V3>& v) {
  double sum = 0;
  for (const V3& x : v)
    for (double c : x) sum += c * c;
  return std::sqrt(sum / (3.0 * v.size()));
}

template <class T>
std::vector<double> as_double(const std::vector<T>& v) {
  return std::vector<double>(v.begin(), v.end());
}

void check_vectors(const std::vector<V3>& got, const std::vector<V3>& want, double rel = 1e-4) {
  REQUIRE(got.size() == want.size());
  const double scale = rms(want);
  REQUIRE(scale > 0);
  for (std::size_t i = 0; i < got.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      INFO("particle " << i << " axis " << a << ": got " << got[i][a] << ", want " << want[i][a]);
      REQUIRE(close(got[i][a], want[i][a], scale, rel));
    }
}

std::vector<std::uint32_t> identity_ids(std::size_t n) {
  std::vector<std::uint32_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::uint32_t>(i);
  return ids;
}

std::vector<double> lambdas_on_device(Fixture& f, const reference::Neighbors& nb, std::vector<float>* density_out = nullptr) {
  const std::size_t n = f.x.size();
  cl::Buffer params = upload_params(f.params), pos = upload(to_float4(f.x)), cnt = upload(device_neighbor_lists(nb, f.params).headers),
             lists = upload(device_neighbor_lists(nb, f.params).slots), ids = upload(identity_ids(n)),
             density = upload(std::vector<float>(n)), lambda = upload(std::vector<float>(n)),
             boundary_gradient = upload(std::vector<float>(4 * n));
  run(kernels().compute_lambda(params, pos, cnt, lists, ids, density, lambda, boundary_gradient, f.resting_solids()),
      n);
  if (density_out) *density_out = download<float>(density, n);
  return as_double(download<float>(lambda, n));
}

}  // namespace

TEST_CASE("host and device agree on the shared struct layout", "[layout]") {
  cl::Buffer params = upload_params(PbfParams{});
  cl::Buffer out = upload(std::vector<std::uint32_t>(64, 0));
  cl::Kernel report(device().program(), "report_shared_layout");  // a test kernel: not one of the solver's
  report.setArg(0, params);
  report.setArg(1, out);
  run(report, 1);
  const std::vector<std::uint32_t> device_layout = download<std::uint32_t>(out, 64);
  std::vector<std::uint32_t> host_layout{sizeof(PbfParams), sizeof(PbfCollider), sizeof(PbfCounters), sizeof(PbfPose)};
#define PBF_HOST_OFFSET(field) host_layout.push_back(offsetof(PbfParams, field));
  PBF_PARAMS_FIELDS(PBF_HOST_OFFSET)
#undef PBF_HOST_OFFSET
  host_layout.push_back(sizeof(PbfSink));  // the sinks' table (kernels/emit.cl)
  host_layout.push_back(offsetof(PbfSink, type));
  host_layout.push_back(sizeof(PbfWhitewater));  // kernels/whitewater.cl's settings
  host_layout.push_back(offsetof(PbfWhitewater, lifetime));
  host_layout.push_back(offsetof(PbfWhitewater, capacity));
  host_layout.push_back(offsetof(PbfWhitewater, bubble_above));
  for (std::size_t i = 0; i < host_layout.size(); ++i) {
    INFO("layout entry " << i);
    CHECK(device_layout[i] == host_layout[i]);
  }
}

TEST_CASE("prefix sum matches a serial exclusive scan for any length", "[prefix_sum]") {
  const std::uint32_t length = GENERATE(1u, 2u, 3u, 255u, 256u, 257u, 511u, 512u, 513u, 1000u, 65537u, 300001u);
  std::mt19937 rng(length);
  std::vector<std::uint32_t> data(length);
  for (auto& v : data) v = rng() % 10;
  cl::Buffer buffer = upload(data);
  PrefixSum scan(device(), length);
  scan.enqueue(buffer);
  const auto got = download<std::uint32_t>(buffer, length);
  INFO("length " << length << " spans " << (length + scan.block_elements() - 1) / scan.block_elements() << " blocks");
  REQUIRE(got == reference::exclusive_scan(data));
}

TEST_CASE("neighbor grid: counting sort, canonical order and neighbor lists match brute force", "[grid]") {
  Fixture f(900);
  const std::size_t n = f.x.size();
  const std::uint32_t cells = f.params.num_cells;
  if (GENERATE(false, true)) {  // the GPU layout of neighbor lists too
    f.params.neighbor_stride_i = 1;
    f.params.neighbor_stride_k = static_cast<std::uint32_t>(n);
  }
  std::vector<std::uint32_t> ids(n);
  for (std::uint32_t i = 0; i < n; ++i) ids[i] = static_cast<std::uint32_t>((i * 7919u) % n);  // scrambled ids
  std::vector<float> zeros4(4 * n, 0.0f);

  cl::Buffer params = upload_params(f.params), predicted = upload(to_float4(f.x)), position = upload(to_float4(f.x)),
             velocity = upload(zeros4), id_buf = upload(ids), particle_cell = upload(std::vector<std::uint32_t>(n)),
             cell_start = upload(std::vector<std::uint32_t>(cells + 1, 0)),
             cell_fill = upload(std::vector<std::uint32_t>(cells + 1, 0)),
             sorted_index = upload(std::vector<std::uint32_t>(n)), pos_out = upload(zeros4), vel_out = upload(zeros4),
             pred_out = upload(zeros4), ids_out = upload(std::vector<std::uint32_t>(n)),
             counts = upload(std::vector<std::uint32_t>(2 * n)),
             lists = upload(std::vector<std::uint16_t>(n * f.params.max_neighbors)),
             counters = upload(std::vector<std::uint32_t>(4, 0));
  cl::Buffer no_sinks = upload(std::vector<std::uint32_t>(1, 0));
  run(kernels().count_particles_per_cell(params, predicted, no_sinks, 0, particle_cell, cell_start), n);
  std::vector<std::uint32_t> ref_counts(cells + 1, 0);
  for (const V3& p : f.x) ref_counts[reference::cell_index(f.params, p)]++;
  REQUIRE(download<std::uint32_t>(cell_start, cells + 1) == ref_counts);

  PrefixSum scan(device(), cells + 1);
  scan.enqueue(cell_start);
  const auto starts = download<std::uint32_t>(cell_start, cells + 1);
  REQUIRE(starts == reference::exclusive_scan(ref_counts));
  REQUIRE(starts[cells] == n);

  run(kernels().scatter_particles_to_cells(params, particle_cell, cell_start, cell_fill, sorted_index), n);
  run(kernels().sort_cells_by_id(params, cell_start, id_buf, sorted_index), cells);
  run(kernels().reorder_particles(params, sorted_index, position, velocity, predicted, id_buf, pos_out, vel_out,
                                  pred_out, ids_out),
      n);
  const auto sorted_ids = download<std::uint32_t>(ids_out, n);
  const auto sorted_x = from_float4(download<float>(pred_out, 4 * n));

  SECTION("sorted by (cell, id): the canonical order") {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> want;
    for (std::size_t i = 0; i < n; ++i) want.emplace_back(reference::cell_index(f.params, f.x[i]), ids[i]);
    std::sort(want.begin(), want.end());
    for (std::size_t k = 0; k < n; ++k) {
      REQUIRE(sorted_ids[k] == want[k].second);
      REQUIRE(reference::cell_index(f.params, sorted_x[k]) == want[k].first);
    }
  }

  SECTION("neighbor lists hold exactly the particles within h") {
    run(kernels().find_neighbors(params, cell_start, pred_out, counts, lists, counters), n);
    const DeviceNeighborLists got_lists{download<std::uint32_t>(counts, 2 * n),
                                        download<std::uint16_t>(lists, n * f.params.max_neighbors)};
    REQUIRE(download<std::uint32_t>(counters, 4)[0] == 0);
    const reference::Neighbors brute = reference::brute_force_neighbors(f.params, sorted_x);
    std::size_t total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<std::uint32_t> list = decode_neighbor_list(got_lists, i, f.params);
      REQUIRE(std::is_sorted(list.begin(), list.end()));
      const std::set<std::uint32_t> got(list.begin(), list.end());
      REQUIRE(got.size() == list.size());  // no duplicates
      REQUIRE(list.size() == got_lists.headers[2 * i] >> 16);
      REQUIRE(got == std::set<std::uint32_t>(brute[i].begin(), brute[i].end()));
      total += list.size();
    }
    REQUIRE(total > 20 * n);  // the test data really exercises dense neighborhoods
  }
}

TEST_CASE("neighbor lists step over 2^16 sorted particles in three slots, which the kernels decode", "[grid]") {
  // A cluster of 27 particles around a corner shared by cells of two z layers, and 70,000 lone
  // particles (1.5 h apart) in the lower layer's cells that sort between the cluster's: the lists
  // of the cluster's lower particles jump over them, a step past 16 bits.
  Fixture f(1);
  const double h = f.ref.h;
  Scene scene = f.scene;
  scene.domain.box = {{0, 0, 0}, {400 * h, 400 * h, 4 * h}};
  const SolverConstants constants = derive_constants(scene);
  std::vector<V3> x;
  for (int k = 0; k < 27; ++k)
    x.push_back({5 * h + 0.2 * h * (k % 3 - 1), 5 * h + 0.2 * h * (k / 3 % 3 - 1), 2 * h + 0.2 * h * (k / 9 - 1)});
  for (int k = 0; x.size() < 70027; ++k) x.push_back({(1 + 1.5 * (k % 260)) * h, (8 + 1.5 * (k / 260)) * h, 1.5 * h});
  const std::size_t n = x.size();
  PbfParams params = make_params(scene, constants, static_cast<std::uint32_t>(n));
  // Sorted by cell, as the grid's reorder leaves them, and the cells' starts.
  std::stable_sort(x.begin(), x.end(), [&](const V3& a, const V3& b) {
    return reference::cell_index(params, a) < reference::cell_index(params, b);
  });
  std::vector<std::uint32_t> per_cell(params.num_cells + 1, 0);
  for (const V3& p : x) per_cell[reference::cell_index(params, p)]++;
  const std::vector<std::uint32_t> starts = reference::exclusive_scan(per_cell);
  cl::Buffer params_buf = upload_params(params), pos = upload(to_float4(x)), cell_start = upload(starts),
             headers = upload(std::vector<std::uint32_t>(2 * n)),
             lists = upload(std::vector<std::uint16_t>(n * params.max_neighbors)),
             counters = upload(std::vector<std::uint32_t>(4, 0));
  run(kernels().find_neighbors(params_buf, cell_start, pos, headers, lists, counters), n);
  REQUIRE(download<std::uint32_t>(counters, 4)[0] == 0);
  const DeviceNeighborLists got{download<std::uint32_t>(headers, 2 * n),
                                download<std::uint16_t>(lists, n * params.max_neighbors)};
  reference::Neighbors nb(n);
  std::size_t escaped = 0;
  auto distance = [&](std::size_t i, std::size_t j) {
    return std::hypot(x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]);
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (x[i][1] > 6 * h) continue;  // the lone ones have no neighbors (checked below)
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && distance(i, j) < h) nb[i].push_back(static_cast<std::uint32_t>(j));
  }
  for (std::size_t i = 0; i < n; ++i) {
    INFO("particle " << i);
    REQUIRE(decode_neighbor_list(got, i, params) == nb[i]);
    const std::uint32_t slots = got.headers[2 * i] & 0xFFFFu, neighbors = got.headers[2 * i] >> 16;
    REQUIRE((slots - neighbors) % 2 == 0);  // each long step takes two slots more
    escaped += slots > neighbors;
  }
  REQUIRE(escaped >= 9);  // the cluster's lower particles: their step from the lower to the upper layer

  // compute_vorticity walks the device's lists: the cluster's vorticity as the reference has it.
  const std::vector<V3> v = random_points(n, {-1, -1, -1}, {1, 1, 1}, 5);
  const std::vector<double> density(n, f.ref.rest_density);
  cl::Buffer vel = upload(to_float4(v)), rho = upload(std::vector<float>(n, static_cast<float>(f.ref.rest_density))),
             omega = upload(std::vector<float>(4 * n));
  run(kernels().compute_vorticity(params_buf, pos, vel, headers, lists, rho, omega), n);
  check_vectors(from_float4(download<float>(omega, 4 * n)), reference::vorticity(f.ref, x, v, nb, density), 1e-3);
}

TEST_CASE("density and lambda match the reference, walls and colliders included", "[lambda]") {
  Fixture f(900);
  if (GENERATE(false, true)) {  // the GPU layout of neighbor lists too
    f.params.neighbor_stride_i = 1;
    f.params.neighbor_stride_k = static_cast<std::uint32_t>(f.x.size());
  }
  // The auto solve leaves compression undamped; a fixed count damps lambda by 1 / (1 + C).
  CHECK(f.params.compression_damping == 0.0f);
  Scene fixed = f.scene;
  fixed.solver.iterations = 4;
  CHECK(make_params(fixed, derive_constants(fixed), 1).compression_damping == 1.0f);
  f.params.compression_damping = GENERATE(0.0f, 1.0f);
  // Mass scaling: off (auto solve, fixed counts that hold the fluid) and at its full ln 2 / s.
  CHECK(f.params.mass_scaling_rate == 0.0f);
  CHECK(f.params.up[1] == 1.0f);
  f.params.mass_scaling_rate = static_cast<float>(GENERATE(0.0, 1.0) * std::log(2.0) / f.ref.spacing);
  const reference::Neighbors nb = reference::brute_force_neighbors(f.params, f.x);
  std::vector<float> density;
  const std::vector<double> lambda = lambdas_on_device(f, nb, &density);
  std::vector<double> ref_density, ref_lambda;
  reference::density_and_lambda(f.params, f.ref, f.x, nb, f.walls, ref_density, ref_lambda);
  const double lambda_scale = max_abs(ref_lambda);
  REQUIRE(lambda_scale > 0);
  std::size_t compressed = 0;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    INFO("particle " << i);
    INFO("density " << density[i] << " want " << ref_density[i]);
    REQUIRE(close(density[i], ref_density[i], f.ref.rest_density, 1e-5));
    REQUIRE(close(lambda[i], ref_lambda[i], lambda_scale, 1e-3));
    compressed += ref_lambda[i] < 0;
  }
  REQUIRE(compressed > f.x.size() / 10);  // some particles are compressed, so lambda is exercised
}

TEST_CASE("the Jacobi step is damped so its fastest mode on the rest lattice shrinks", "[lambda][jacobi]") {
  // Undamped, the constraint's Jacobi operator has eigenvalues up to about 2.8 at h = 2 s: those
  // waves' error changes by 1 - 2.8 = -1.8 per iteration, so they grow.
  const Fixture f(1);
  INFO("host weight " << f.constants.jacobi_weight << ", reference " << f.ref.jacobi_weight << ", fastest mode "
                      << f.ref.fastest_jacobi_mode);
  CHECK(f.ref.fastest_jacobi_mode > 2.6);
  CHECK(f.ref.fastest_jacobi_mode < 3.0);
  CHECK(std::abs(f.constants.jacobi_weight / f.ref.jacobi_weight - 1) < 0.01);
  CHECK(f.params.jacobi_weight == static_cast<float>(f.constants.jacobi_weight));
  // Every mode's error factor 1 - w mu lies in (-1, 1): the damped step converges.
  CHECK(f.ref.jacobi_weight * f.ref.fastest_jacobi_mode < 2);
  // The axis wave of 4 spacings, summed by hand over the resting neighborhood: 2.45, already
  // above 2, and below the fastest mode.
  const double s = f.ref.spacing, h = f.ref.h;
  double upward = 0, squares = f.ref.relaxation;
  for (int k = -2; k <= 2; ++k)
    for (int j = -2; j <= 2; ++j)
      for (int i = -2; i <= 2; ++i) {
        const reference::V3 r{i * s, j * s, k * s};
        const double l = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (l <= 0 || l >= h) continue;
        const reference::V3 g = reference::spiky_gradient(h, r);
        const double scale = f.ref.mass / f.ref.rest_density;
        squares += scale * scale * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        upward += std::sin(M_PI / 2 * k) * scale * g[2];
      }
  const double axis_wave = upward * upward / squares;
  INFO("axis wave " << axis_wave);
  CHECK(axis_wave > 2.3);
  CHECK(axis_wave < f.ref.fastest_jacobi_mode);
}

TEST_CASE("mass scaling is off for the auto solve and ramps in as a fixed count's load grows", "[lambda][stack]") {
  Fixture f(1);
  const double s = f.ref.spacing, full = std::log(2.0) / s;
  CHECK(mass_scaling_rate(f.scene, 1.0 / 60) == 0);  // auto: the solve runs to its error target
  Scene fixed = f.scene;
  fixed.solver.iterations = 4;
  const double height = fixed.domain.box.max[1] - fixed.domain.box.min[1];
  // load = |g| dt^2 H / (K s^2): solve for the dt that gives a load
  auto dt_for = [&](double load) { return std::sqrt(load * 4 * s * s / (9.81 * height)); };
  CHECK(mass_scaling_load(fixed, dt_for(0.5)) == Approx(0.5).epsilon(1e-3));
  CHECK(mass_scaling_rate(fixed, dt_for(0.9 * kMassScalingLoadHeld)) == 0);
  const double mid = mass_scaling_rate(fixed, dt_for(1.5 * kMassScalingLoadHeld));
  CHECK(mid == Approx(0.5 * full).epsilon(1e-3));
  CHECK(mass_scaling_rate(fixed, dt_for(2 * kMassScalingLoadHeld)) == Approx(full).epsilon(1e-6));
  CHECK(mass_scaling_rate(fixed, dt_for(10 * kMassScalingLoadHeld)) == Approx(full).epsilon(1e-6));
  fixed.solver.iterations = 40;  // ten times the iterations carry ten times the load
  CHECK(mass_scaling_rate(fixed, dt_for(10 * kMassScalingLoadHeld)) == 0);
  fixed.solver.gravity = {0, 0, 0};
  CHECK(mass_scaling_rate(fixed, 1.0) == 0);
  CHECK(make_params(fixed, derive_constants(fixed), 1).up[1] == 0.0f);
}

TEST_CASE("delta p with artificial pressure matches the reference", "[delta_p]") {
  Fixture f(900);
  if (GENERATE(false, true)) {  // the GPU layout of neighbor lists too
    f.params.neighbor_stride_i = 1;
    f.params.neighbor_stride_k = static_cast<std::uint32_t>(f.x.size());
  }
  f.params.mass_scaling_rate = static_cast<float>(GENERATE(0.0, 1.0) * std::log(2.0) / f.ref.spacing);
  const reference::Neighbors nb = reference::brute_force_neighbors(f.params, f.x);
  std::vector<double> ref_density, ref_lambda;
  reference::density_and_lambda(f.params, f.ref, f.x, nb, f.walls, ref_density, ref_lambda);
  const std::size_t n = f.x.size();
  std::vector<float> lambda_f(ref_lambda.begin(), ref_lambda.end());
  std::vector<double> lambda_d(lambda_f.begin(), lambda_f.end());
  cl::Buffer params = upload_params(f.params), pos = upload(to_float4(f.x)), cnt = upload(device_neighbor_lists(nb, f.params).headers),
             lists = upload(device_neighbor_lists(nb, f.params).slots), lambda = upload(lambda_f), ids = upload(identity_ids(n)),
             density = upload(std::vector<float>(n)),
             boundary_gradient = upload(std::vector<float>(4 * n)), delta = upload(std::vector<float>(4 * n));
  // compute_lambda leaves the solids' gradients delta p reads; then the reference's
  // lambdas replace the device's, so this test sees delta p alone.
  cl::Buffer scratch = upload(std::vector<float>(n));
  run(kernels().compute_lambda(params, pos, cnt, lists, ids, density, scratch, boundary_gradient,
                               f.resting_solids()),
      n);
  run(kernels().compute_delta_p(params, pos, cnt, lists, ids, boundary_gradient, lambda, delta), n);
  check_vectors(from_float4(download<float>(delta, 4 * n)), reference::delta_p(f.params, f.ref, f.x, nb, lambda_d, f.walls),
                1e-3);
}

TEST_CASE("collision keeps particles in the domain and out of colliders", "[collide]") {
  Fixture f(2000, 11);
  const std::size_t n = f.x.size();
  std::vector<V3> delta = random_points(n, {-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}, 12);
  cl::Buffer params = upload_params(f.params), pos = upload(to_float4(f.x)), d = upload(to_float4(delta));
  run(kernels().apply_delta_p(params, pos, d, f.resting_solids()), n);
  const auto got = from_float4(download<float>(pos, 4 * n));
  std::vector<V3> want(n);
  for (std::size_t i = 0; i < n; ++i) {
    const V3 moved{float(f.x[i][0] + float(delta[i][0])), float(f.x[i][1] + float(delta[i][1])),
                   float(f.x[i][2] + float(delta[i][2]))};
    want[i] = reference::collide(f.params, f.ref, moved, f.walls);
    for (int a = 0; a < 3; ++a) {  // half a spacing from every wall
      REQUIRE(got[i][a] >= float(f.walls.min[a] + 0.5 * f.ref.spacing) - 1e-6f);
      REQUIRE(got[i][a] <= float(f.walls.max[a] - 0.5 * f.ref.spacing) + 1e-6f);
    }
  }
  check_vectors(got, want, 1e-5);
}

TEST_CASE("vorticity and XSPH viscosity match the reference", "[vorticity][xsph]") {
  Fixture f(900, 21);
  const std::size_t n = f.x.size();
  const reference::Neighbors nb = reference::brute_force_neighbors(f.params, f.x);
  const std::vector<V3> v = random_points(n, {-1, -1, -1}, {1, 1, 1}, 22);
  std::vector<double> density, lambda;
  reference::density_and_lambda(f.params, f.ref, f.x, nb, f.walls, density, lambda);
  std::vector<float> density_f(density.begin(), density.end());
  density.assign(density_f.begin(), density_f.end());
  cl::Buffer params = upload_params(f.params), pos = upload(to_float4(f.x)), vel = upload(to_float4(v)),
             cnt = upload(device_neighbor_lists(nb, f.params).headers), lists = upload(device_neighbor_lists(nb, f.params).slots),
             rho = upload(density_f), omega = upload(std::vector<float>(4 * n)), out = upload(std::vector<float>(4 * n));

  run(kernels().compute_vorticity(params, pos, vel, cnt, lists, rho, omega), n);
  const std::vector<V3> omega_device = from_float4(download<float>(omega, 4 * n));
  check_vectors(omega_device, reference::vorticity(f.ref, f.x, v, nb, density), 1e-3);

  // Feed the reference the device's omega so the second pass is tested on its own.
  run(kernels().apply_vorticity_and_viscosity(params, pos, vel, omega, cnt, lists, rho, out, f.resting_solids()), n);
  check_vectors(from_float4(download<float>(out, 4 * n)),
                reference::vorticity_and_viscosity(f.params, f.ref, f.x, v, as_float(omega_device), nb, density, f.walls),
                1e-3);
}

TEST_CASE("the curvature coefficient gives a large sphere Laplace's pressure 2 sigma / R", "[surface_tension]") {
  // The pressure the curvature term builds at the centre of spheres of particles on the lattice,
  // with the reference's own normals and densities, at radii the host's calibration does not use:
  // within 5% of Laplace's at 7 and 9 h, and within 1.5% extrapolated (linearly in 1 / R) to a
  // large drop, as the host's coefficient promises.
  Fixture f(1);
  constexpr double sigma = 0.0728;
  f.scene.solver.surface_tension = sigma;
  const double curvature = surface_tension_coefficients(f.scene, f.constants).curvature;
  double pressure_times_radius[2];
  const double radii_in_h[2] = {7, 9};
  for (int k = 0; k < 2; ++k) {
    const double radius = radii_in_h[k] * f.ref.h;
    const double pressure = reference::curvature_pressure_in_sphere(f.ref, curvature, radius);
    INFO("a sphere of " << radii_in_h[k] << " h: " << pressure << " Pa, Laplace " << 2 * sigma / radius << " Pa");
    CHECK(pressure == Approx(2 * sigma / radius).epsilon(0.05));
    pressure_times_radius[k] = pressure * radius;
  }
  const double large = (pressure_times_radius[1] * radii_in_h[1] - pressure_times_radius[0] * radii_in_h[0]) /
                       (radii_in_h[1] - radii_in_h[0]);
  CHECK(large == Approx(2 * sigma).epsilon(0.015));
}

TEST_CASE("surface tension and adhesion match the reference, walls and colliders included", "[surface_tension]") {
  Fixture f(900, 31);
  // sigma large enough that the cohesion dominates float noise; walls and both colliders wet.
  constexpr double sigma = 0.5, wall_adhesion = 0.7;
  const std::vector<double> collider_adhesion = {1.0, 0.3};
  f.scene.solver.surface_tension = sigma;
  f.scene.domain.adhesion = wall_adhesion;
  for (std::size_t k = 0; k < f.scene.colliders.size(); ++k) f.scene.colliders[k].adhesion = collider_adhesion[k];
  const std::size_t n = f.x.size();
  f.params = make_params(f.scene, f.constants, static_cast<std::uint32_t>(n));
  f.params.dt = static_cast<float>(kTestDt);
  f.params.inv_dt = static_cast<float>(1 / kTestDt);

  // The host's coefficients against the reference's own derivation from the paper's kernels.
  reference::SurfaceTension want = reference::surface_tension_constants(f.ref, sigma);
  const SurfaceTensionCoefficients got = surface_tension_coefficients(f.scene, f.constants);
  CHECK(got.gamma == Approx(want.gamma).epsilon(1e-6));
  want.curvature = got.curvature;  // checked against Laplace's pressure in the next test
  CHECK(got.adhesion_per_unit == Approx(want.pull_per_adhesion).epsilon(1e-3));
  REQUIRE(got.gamma > 0);

  const reference::Neighbors nb = reference::brute_force_neighbors(f.params, f.x);
  // At rest, so the velocity afterwards is dt a itself, not a small change of a larger value.
  std::vector<V3> v(n, V3{0, 0, 0});
  std::vector<double> density, lambda;
  reference::density_and_lambda(f.params, f.ref, f.x, nb, f.walls, density, lambda);
  std::vector<float> density_f(density.begin(), density.end());
  density.assign(density_f.begin(), density_f.end());
  cl::Buffer params = upload_params(f.params), pos = upload(to_float4(f.x)), vel = upload(to_float4(v)),
             cnt = upload(device_neighbor_lists(nb, f.params).headers), lists = upload(device_neighbor_lists(nb, f.params).slots),
             normal = upload(std::vector<float>(4 * n)), predicted_out = upload(std::vector<float>(4 * n));
  run(kernels().compute_surface_normals(params, pos, cnt, lists, normal, f.resting_solids()), n);
  const std::vector<float> normal_and_density = download<float>(normal, 4 * n);
  check_vectors(from_float4(normal_and_density), reference::surface_normals(f.ref, f.x, nb), 1e-3);
  for (std::size_t i = 0; i < n; ++i) {
    INFO("particle " << i);
    REQUIRE(close(normal_and_density[4 * i + 3], density[i], f.ref.rest_density));
  }

  run(kernels().apply_surface_tension(params, pos, cnt, lists, normal, vel, predicted_out, f.resting_solids()), n);
  const std::vector<V3> want_predicted =
      reference::surface_tension(f.params, f.ref, want, f.x, v, nb, density, f.walls, wall_adhesion, collider_adhesion);
  check_vectors(from_float4(download<float>(vel, 4 * n)), v, 2e-3);
  check_vectors(from_float4(download<float>(predicted_out, 4 * n)), want_predicted, 1e-5);
}

TEST_CASE("walls are fluid at rest: the rest lattice beside walls, edges and a corner is at rest density",
          "[walls]") {
  // A block of rest lattice filling a box corner: every particle's density must be rest density,
  // the walls standing in exactly for the missing neighbors (the reference's constants are its own
  // brute-force lattice sums). Interior, face, edge and corner particles are all there.
  Fixture f(1);
  f.params.num_colliders = 0;
  const double s = f.ref.spacing;
  std::vector<V3> x;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) x.push_back({(i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s});
  f.x = x;
  f.params.num_particles = static_cast<std::uint32_t>(x.size());
  const reference::Neighbors nb = reference::brute_force_neighbors(f.params, x);
  std::vector<float> rho_device;
  lambdas_on_device(f, nb, &rho_device);
  std::vector<double> rho_ref, lambda_ref;
  reference::density_and_lambda(f.params, f.ref, x, nb, f.walls, rho_ref, lambda_ref);
  const double rho0 = f.ref.rest_density;
  for (std::size_t i = 0; i < x.size(); ++i) {
    // Only particles whose whole neighborhood is lattice or wall (the block's far faces are a
    // free surface).
    if (x[i][0] > 3 * s || x[i][1] > 3 * s || x[i][2] > 3 * s) continue;
    INFO("particle " << i << " at " << x[i][0] / s << ", " << x[i][1] / s << ", " << x[i][2] / s << " spacings");
    CHECK(rho_device[i] == Approx(rho_ref[i]).epsilon(2e-4));
    const int walls_touched = (x[i][0] < s) + (x[i][1] < s) + (x[i][2] < s);
    // Faces and edges: exact. Corners leave out what lies beyond all three walls at once.
    const double tolerance = walls_touched <= 2 ? 1e-3 : 0.01;
    CHECK(rho_device[i] / rho0 == Approx(1.0).margin(tolerance));
  }
  // One spacing away from the nearest lattice position the wall adds less, one h away nothing.
  CHECK(reference::wall_density(f.ref, 0.5 * s) > reference::wall_density(f.ref, 1.0 * s));
  CHECK(reference::wall_density(f.ref, f.ref.h) == 0.0);
}

TEST_CASE("particles on one point are pushed apart, opposite ways, the same way every run", "[coincident]") {
  // Two particles exactly on one point have no direction between them: the spiky gradient is
  // zero, and before this rule nothing ever separated them again.
  Fixture f(3);
  f.params.num_colliders = 0;
  f.x = {{0.3, 0.25, 0.2}, {0.3, 0.25, 0.2}, {0.3 + 0.4 * f.ref.spacing, 0.25, 0.2}};
  const reference::Neighbors nb = reference::brute_force_neighbors(f.params, f.x);
  const std::size_t n = f.x.size();
  auto delta_p_on_device = [&] {
    cl::Buffer params = upload_params(f.params), pos = upload(to_float4(f.x)), cnt = upload(device_neighbor_lists(nb, f.params).headers),
               lists = upload(device_neighbor_lists(nb, f.params).slots), ids = upload(identity_ids(n)),
               density = upload(std::vector<float>(n)), lambda = upload(std::vector<float>(n)),
                 boundary_gradient = upload(std::vector<float>(4 * n)), delta = upload(std::vector<float>(4 * n));
    run(kernels().compute_lambda(params, pos, cnt, lists, ids, density, lambda, boundary_gradient,
                                 f.resting_solids()),
        n);
    run(kernels().compute_delta_p(params, pos, cnt, lists, ids, boundary_gradient, lambda, delta), n);
    return from_float4(download<float>(delta, 4 * n));
  };
  const std::vector<V3> dp = delta_p_on_device();
  const V3 apart{dp[0][0] - dp[1][0], dp[0][1] - dp[1][1], dp[0][2] - dp[1][2]};
  CHECK(std::sqrt(apart[0] * apart[0] + apart[1] * apart[1] + apart[2] * apart[2]) > 1e-3 * f.ref.spacing);
  const std::vector<V3> again = delta_p_on_device();
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) CHECK(again[i][a] == dp[i][a]);
}

TEST_CASE("moving colliders: density, collision, drag and friction match the reference where the pose puts them",
          "[lambda][collide][xsph][moving]") {
  Fixture f(900, 31);  // as dense as the other cases: no list longer than max_neighbors
  const std::size_t n = f.x.size();
  ColliderAnimation turn;  // the block: moved and turned about two axes, with friction
  turn.keys = {{0.0, {0, 0, 0}, {0, 0, 0}}, {1.0, {0.05, 0.02, 0}, {0, 40, 10}}};
  f.scene.colliders[0].animation = turn;
  f.scene.colliders[0].friction = 0.4;
  ColliderAnimation sway;  // the ball: the seed's sine motion, free slip
  sway.type = ColliderAnimation::Type::Sine;
  sway.translate = {0.1, 0, 0.05};
  sway.period = 1;
  f.scene.colliders[1].animation = sway;
  f.scene.colliders[1].no_slip = false;
  f.params = make_params(f.scene, f.constants, static_cast<std::uint32_t>(n));
  f.params.dt = static_cast<float>(kTestDt);
  f.params.inv_dt = static_cast<float>(1 / kTestDt);
  const std::vector<PbfPose> poses = collider_poses(f.scene, 0.37);
  f.walls.poses = poses;
  REQUIRE(std::abs(poses[0].spin[1]) > 0.5);      // turning (rad/s)
  REQUIRE(std::abs(poses[1].velocity[0]) > 0.1);  // moving
  const reference::Neighbors nb = reference::brute_force_neighbors(f.params, f.x);
  cl::Buffer params = upload_params(f.params), pos = upload(to_float4(f.x)), cnt = upload(device_neighbor_lists(nb, f.params).headers),
             lists = upload(device_neighbor_lists(nb, f.params).slots), ids = upload(identity_ids(n)),
             density = upload(std::vector<float>(n)), lambda = upload(std::vector<float>(n)),
             boundary_gradient = upload(std::vector<float>(4 * n));
  const Solids posed{f.box_min, f.box_max, upload(poses), upload(std::vector<float>(1))};

  SECTION("density and lambda") {
    run(kernels().compute_lambda(params, pos, cnt, lists, ids, density, lambda, boundary_gradient, posed), n);
    std::vector<double> ref_density, ref_lambda;
    reference::density_and_lambda(f.params, f.ref, f.x, nb, f.walls, ref_density, ref_lambda);
    const std::vector<float> got = download<float>(density, n);
    std::size_t near_moved_solid = 0;
    for (std::size_t i = 0; i < n; ++i) {
      INFO("particle " << i << ": density " << got[i] << " want " << ref_density[i]);
      REQUIRE(close(got[i], ref_density[i], f.ref.rest_density, 1e-5));
      V3 unused;
      PbfParams walls_only = f.params;
      walls_only.num_colliders = 0;
      near_moved_solid += reference::boundary_density(f.params, f.ref, f.x[i], f.walls, unused) >
                          reference::boundary_density(walls_only, f.ref, f.x[i], f.walls, unused) + 1;
    }
    REQUIRE(near_moved_solid > 20);  // the posed colliders are really sampled
  }
  SECTION("collision") {
    std::vector<V3> delta = random_points(n, {-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}, 32);
    cl::Buffer d = upload(to_float4(delta));
    run(kernels().apply_delta_p(params, pos, d, posed), n);
    const auto got = from_float4(download<float>(pos, 4 * n));
    std::vector<V3> want(n);
    for (std::size_t i = 0; i < n; ++i)
      want[i] = reference::collide(f.params, f.ref,
                                   {float(f.x[i][0] + float(delta[i][0])), float(f.x[i][1] + float(delta[i][1])),
                                    float(f.x[i][2] + float(delta[i][2]))},
                                   f.walls);
    check_vectors(got, want, 1e-5);
  }
  SECTION("XSPH drag with the solids' velocity, and friction") {
    const std::vector<V3> v = random_points(n, {-1, -1, -1}, {1, 1, 1}, 33);
    std::vector<double> rho, lam;
    reference::density_and_lambda(f.params, f.ref, f.x, nb, f.walls, rho, lam);
    std::vector<float> rho_f(rho.begin(), rho.end());
    rho.assign(rho_f.begin(), rho_f.end());
    cl::Buffer vel = upload(to_float4(v)), r = upload(rho_f), omega = upload(std::vector<float>(4 * n)),
               out = upload(std::vector<float>(4 * n));
    run(kernels().compute_vorticity(params, pos, vel, cnt, lists, r, omega), n);
    const std::vector<V3> omega_device = from_float4(download<float>(omega, 4 * n));
    run(kernels().apply_vorticity_and_viscosity(params, pos, vel, omega, cnt, lists, r, out, posed), n);
    check_vectors(from_float4(download<float>(out, 4 * n)),
                  reference::vorticity_and_viscosity(f.params, f.ref, f.x, v, as_float(omega_device), nb, rho, f.walls),
                  1e-3);
  }
}

// Whitewater (kernels/whitewater.cl, Ihmsen et al. 2012) against reference.cpp's own reading of
// the paper: emission counts, the emitted particles, advection and compaction.
namespace {

WhitewaterKernels& whitewater_kernels() {
  static WhitewaterKernels k(device().program());
  return k;
}

cl::Buffer upload_whitewater(const PbfWhitewater& w) {
  return cl::Buffer(device().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(PbfWhitewater),
                    const_cast<PbfWhitewater*>(&w));
}

// Settings with every ramp's linear part reached by the test data (so each potential matters).
PbfWhitewater test_whitewater(const reference::Constants& c, std::uint32_t capacity) {
  PbfWhitewater w{};
  w.trapped_air[0] = 5.0f;
  w.trapped_air[1] = 30.0f;
  w.trapped_air[2] = 600.0f;
  w.wave_crest[0] = 0.5f;
  w.wave_crest[1] = 5.0f;
  w.wave_crest[2] = 600.0f;
  w.speed[0] = 1.0f;
  w.speed[1] = 3.0f;
  w.lifetime = 0.5f;
  w.drag = 5.0f;
  w.buoyancy = 2.0f;
  w.bubble_drag = 0.5f;
  w.emit_radius = static_cast<float>(0.5 * c.spacing);
  w.spread = 0.1f;
  w.capacity = capacity;
  w.spray_below = 6;
  w.bubble_above = 20;
  return w;
}

double norm(const V3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
V3 minus(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot3(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Fluid at random positions with random directions and speeds 0..4 m/s: a quarter below the
// speed ramp (no emission), the rest on it or above; ids scrambled so the draws' seeds vary.
struct EmissionCase {
  Fixture f{900, 41};
  std::size_t n = f.x.size();
  PbfWhitewater w = test_whitewater(f.ref, 0);
  double rate_scale;
  std::vector<V3> v;
  std::vector<std::uint32_t> ids, neighbor_count;
  reference::Neighbors nb = reference::brute_force_neighbors(f.params, f.x);
  std::vector<V3> normals;  // compute_surface_normals' n, as the device left it
  std::uint32_t step = 12345, slots = static_cast<std::uint32_t>(n) + 17;
  cl::Buffer params, pos, vel, id_buf, cnt, lists, normal;
  std::vector<std::uint32_t> counts;  // the device's

  /// rate_scale multiplies both rates (large: most counts reach PBF_WHITEWATER_MAX_EMIT).
  explicit EmissionCase(double scale = 1) : rate_scale(scale) {
    w.trapped_air[2] *= static_cast<float>(scale);
    w.wave_crest[2] *= static_cast<float>(scale);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> speed(0.0, 4.0);
    for (const V3& d : random_points(n, {-1, -1, -1}, {1, 1, 1}, 43)) {
      const double l = norm(d), s = speed(rng);
      v.push_back({s * d[0] / l, s * d[1] / l, s * d[2] / l});
    }
    v = as_float(v);
    for (std::size_t i = 0; i < n; ++i) ids.push_back(static_cast<std::uint32_t>((i * 7919u) % n + 100000u));
    for (const auto& l : nb) neighbor_count.push_back(static_cast<std::uint32_t>(l.size()));
    params = upload_params(f.params);
    pos = upload(to_float4(f.x));
    vel = upload(to_float4(v));
    id_buf = upload(ids);
    cnt = upload(device_neighbor_lists(nb, f.params).headers);
    lists = upload(device_neighbor_lists(nb, f.params).slots);
    normal = upload(std::vector<float>(4 * n));
    run(kernels().compute_surface_normals(params, pos, cnt, lists, normal, f.resting_solids()), n);
    normals = from_float4(download<float>(normal, 4 * n));
    cl::Buffer settings = upload_whitewater(w), out = upload(std::vector<std::uint32_t>(slots, 99u));
    run(whitewater_kernels().whitewater_emission_counts(params, settings, pos, vel, id_buf, cnt, lists, normal, step,
                                                        slots, out),
        slots);
    counts = download<std::uint32_t>(out, slots);
  }
};

}  // namespace

TEST_CASE("whitewater draws: the reference's replica of the kernels' hash is uniform", "[whitewater]") {
  double sum = 0, lowest = 1, highest = 0;
  constexpr int samples = 20000;
  for (int k = 0; k < samples; ++k) {
    const double u = reference::whitewater_random(static_cast<std::uint32_t>(k), 3u, 0u);
    sum += u;
    lowest = std::min(lowest, u);
    highest = std::max(highest, u);
  }
  CHECK(sum / samples == Approx(0.5).margin(0.01));
  CHECK(lowest >= 0.0);
  CHECK(lowest < 0.001);
  CHECK(highest < 1.0);
  CHECK(highest > 0.999);
  CHECK(reference::whitewater_random(1, 2, 3) != reference::whitewater_random(1, 2, 4));
  CHECK(reference::whitewater_random(1, 2, 3) != reference::whitewater_random(1, 3, 3));
}

TEST_CASE("whitewater emission counts match the reference: trapped air, wave crests, speed and the draw",
          "[whitewater][emission]") {
  const double rate_scale = GENERATE(1.0, 100.0);
  EmissionCase e(rate_scale);
  const std::size_t n = e.n;
  // The normals the counts read are compute_surface_normals' (their own test checks them closely).
  check_vectors(e.normals, reference::surface_normals(e.f.ref, e.f.x, e.nb), 1e-3);
  const reference::WhitewaterEmission want =
      reference::whitewater_emission(e.f.params, e.w, e.f.x, e.v, e.ids, e.nb, e.normals, e.step);
  std::size_t excused = 0, zero = 0, one = 0, more = 0, capped = 0, slow = 0, ramped_speed = 0, air_ramped = 0, crest = 0,
              crest_ramped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double sum = want.expected[i] + want.draw[i];
    INFO("particle " << i << ": expected " << want.expected[i] << " + draw " << want.draw[i] << ", trapped air "
                     << want.trapped_air[i] << ", wave crest " << want.wave_crest[i] << ", speed potential "
                     << want.speed_potential[i] << "; got " << e.counts[i] << ", want " << want.count[i]);
    if (e.counts[i] != want.count[i]) {
      // float sums on the device: only a draw that lands on an integer boundary may round either way
      REQUIRE(std::abs(sum - std::round(sum)) < 1e-3);
      REQUIRE(std::abs(static_cast<double>(e.counts[i]) - want.count[i]) == 1);
      ++excused;
    }
    zero += want.count[i] == 0;
    one += want.count[i] == 1;
    more += want.count[i] > 1;
    capped += want.count[i] == PBF_WHITEWATER_MAX_EMIT;
    slow += want.speed_potential[i] == 0;
    ramped_speed += want.speed_potential[i] > 0 && want.speed_potential[i] < 1;
    air_ramped += want.trapped_air[i] > e.w.trapped_air[0] && want.trapped_air[i] < e.w.trapped_air[1];
    crest += want.wave_crest[i] > 0;
    crest_ramped += want.wave_crest[i] > e.w.wave_crest[0] && want.wave_crest[i] < e.w.wave_crest[1];
  }
  INFO("counts 0: " << zero << ", 1: " << one << ", more: " << more << ", at the cap " << capped << "; slow " << slow << ", on the speed ramp "
                    << ramped_speed << "; trapped air on its ramp " << air_ramped << "; at a crest " << crest
                    << ", on its ramp " << crest_ramped << "; excused " << excused);
  CHECK(excused <= n / 100);
  // The data exercises every part: no emission, one, several; each ramp's linear part; crests.
  CHECK(zero > n / 10);
  CHECK(slow > n / 10);
  if (rate_scale > 1) {
    CHECK(capped > n / 2);
  } else {
    CHECK(capped == 0);
    CHECK(one > n / 10);
    CHECK(more > n / 10);
  }
  CHECK(ramped_speed > n / 10);
  CHECK(air_ramped > n / 10);
  CHECK(crest > n / 50);
  CHECK(crest_ramped > n / 100);
  // Past the particles, zeros for the scan.
  for (std::size_t i = n; i < e.slots; ++i) {
    INFO("slot " << i);
    REQUIRE(e.counts[i] == 0);
  }
}

TEST_CASE("emit_whitewater fills each emitter's cylinder, ids and types in scan order, nothing past the capacity",
          "[whitewater][emission]") {
  EmissionCase e;
  const std::size_t n = e.n;
  const std::vector<std::uint32_t> offsets = reference::exclusive_scan(e.counts);
  const std::uint32_t total = offsets[e.slots - 1];
  REQUIRE(total > n / 2);
  const std::uint32_t live = 37, next_id = 5000, dropped = 3;
  const bool cut_short = GENERATE(false, true);
  const std::uint32_t capacity = cut_short ? live + total / 2 : live + total + 5;
  // The type reads the emitter's neighbor count plus the emitter: some shown thin (spray), some at
  // each threshold, so all three types and both boundaries are born.
  std::vector<std::uint32_t> type_count = e.neighbor_count;
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 5 == 0) type_count[i] = static_cast<std::uint32_t>(i / 5 % 8);
    if (i % 5 == 1) type_count[i] = i / 5 % 2 ? e.w.spray_below - 1 : e.w.bubble_above - 1 + (i / 10 % 2);
  }
  // emit_whitewater reads the count from the neighbor lists' headers (neighbors << 16).
  std::vector<std::uint32_t> type_headers(2 * n, 0);
  for (std::size_t i = 0; i < n; ++i) type_headers[2 * i] = type_count[i] << 16;
  cl::Buffer type_cnt = upload(type_headers);
  const std::uint32_t buffer_slots = live + total + 64;  // room past the capacity, to see nothing lands there
  PbfWhitewater w = e.w;
  w.capacity = capacity;
  constexpr float sentinel = -7.0f;
  constexpr std::uint32_t no_id = 0xFFFFFFFFu;
  cl::Buffer settings = upload_whitewater(w), offset_buf = upload(offsets),
             state = upload(std::vector<std::uint32_t>{live, next_id, dropped, 0}),
             white_x = upload(std::vector<float>(4 * buffer_slots, sentinel)),
             white_v = upload(std::vector<float>(4 * buffer_slots, sentinel)),
             white_ids = upload(std::vector<std::uint32_t>(buffer_slots, no_id));
  run(whitewater_kernels().emit_whitewater(e.params, settings, e.pos, e.vel, e.id_buf, type_cnt, offset_buf, e.step,
                                           state, white_x, white_v, white_ids),
      n);
  run(whitewater_kernels().finish_whitewater_emission(settings, offset_buf, e.slots, state), 1);
  const std::vector<float> x4 = download<float>(white_x, 4 * buffer_slots), v4 = download<float>(white_v, 4 * buffer_slots);
  const std::vector<std::uint32_t> got_ids = download<std::uint32_t>(white_ids, buffer_slots);
  const std::vector<std::uint32_t> got_state = download<std::uint32_t>(state, 4);

  const std::uint32_t stored = std::min(total, capacity - live);
  CHECK(got_state[0] == live + stored);
  CHECK(got_state[1] == next_id + total);
  CHECK(got_state[2] == dropped + (total - stored));
  CHECK(got_state[3] == 0);
  if (cut_short) REQUIRE(stored < total);

  const double radius_limit = 0.5 * e.f.ref.spacing;
  std::vector<bool> written(buffer_slots, false);
  std::size_t angle_pairs = 0, types_seen[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const V3 xi = e.f.x[i], vi = e.v[i];
    const double speed = norm(vi);
    const V3 axis{vi[0] / speed, vi[1] / speed, vi[2] / speed};
    V3 first_radial{0, 0, 0};
    double first_angle = 0;
    for (std::uint32_t k = 0; k < e.counts[i]; ++k) {
      const std::uint32_t slot = live + offsets[i] + k;
      INFO("emitter " << i << " particle " << k << " slot " << slot);
      if (slot >= capacity) {
        REQUIRE(got_ids[slot] == no_id);
        continue;
      }
      written[slot] = true;
      REQUIRE(got_ids[slot] == next_id + offsets[i] + k);
      const int type = reference::whitewater_type(w, type_count[i] + 1);  // the emitter counts too
      ++types_seen[type];
      REQUIRE(v4[4 * slot + 3] == static_cast<float>(type));
      REQUIRE(x4[4 * slot + 3] == 0.0f);  // age
      const V3 d = minus({x4[4 * slot], x4[4 * slot + 1], x4[4 * slot + 2]}, xi);
      const double along = dot3(d, axis);
      const V3 radial{d[0] - along * axis[0], d[1] - along * axis[1], d[2] - along * axis[2]};
      const double radius = norm(radial);
      // In the cylinder around the emitter's path over the step...
      const double tol = 2e-6;
      REQUIRE(along >= -tol);
      REQUIRE(along <= speed * e.f.params.dt + tol);
      REQUIRE(radius <= radius_limit + tol);
      // ...where the paper's cylinder coordinates from the draws put it.
      const reference::WhitewaterBirth birth = reference::whitewater_birth(e.f.params, w, speed, e.ids[i], e.step, k);
      INFO("along " << along << " want " << birth.along << "; radius " << radius << " want " << birth.radius);
      REQUIRE(std::abs(along - birth.along) <= tol);
      REQUIRE(std::abs(radius - birth.radius) <= tol);
      // The emitter's velocity plus a spread outward from the axis, as large as the draw says.
      const V3 dv = minus({v4[4 * slot], v4[4 * slot + 1], v4[4 * slot + 2]}, vi);
      const double vtol = 2e-4 * speed;
      REQUIRE(std::abs(dot3(dv, axis)) <= vtol);
      REQUIRE(std::abs(norm(dv) - birth.radial_speed) <= vtol);
      if (radius < 0.05 * radius_limit) continue;  // no direction to compare
      const V3 unit{radial[0] / radius, radial[1] / radius, radial[2] / radius};
      for (int a = 0; a < 3; ++a) REQUIRE(std::abs(dv[a] - birth.radial_speed * unit[a]) <= vtol);
      // The angle draw: turned from the emitter's first particle by the draws' difference.
      if (first_radial == V3{0, 0, 0}) {
        first_radial = unit;
        first_angle = birth.angle;
      } else {
        const double c = dot3(first_radial, unit), turn = birth.angle - first_angle;
        INFO("cos " << c << " want " << std::cos(turn));
        REQUIRE(std::abs(c - std::cos(turn)) < 1e-3);
        ++angle_pairs;
      }
    }
  }
  CHECK(angle_pairs > 50);
  CHECK(types_seen[0] > 20);
  CHECK(types_seen[1] > 20);
  CHECK(types_seen[2] > 20);
  for (std::uint32_t slot = 0; slot < buffer_slots; ++slot) {
    if (written[slot]) continue;
    INFO("slot " << slot << " (live " << live << ", capacity " << capacity << ")");
    REQUIRE(got_ids[slot] == no_id);
    for (int a = 0; a < 4; ++a) {
      REQUIRE(x4[4 * slot + a] == sentinel);
      REQUIRE(v4[4 * slot + a] == sentinel);
    }
  }
  std::size_t emitted = 0;
  for (bool b : written) emitted += b;
  CHECK(emitted == stored);
}

TEST_CASE("advect_whitewater classifies by the fluid within h, moves spray, foam and bubbles, ages and flags",
          "[whitewater][advect]") {
  Fixture f(1);
  // Fluid in the lower half of the domain, dense (about 40 neighbors inside): bubbles in it, foam
  // about its surface, spray above.
  std::vector<V3> fluid = random_points(600, {0, 0, 0}, {0.6, 0.25, 0.4}, 51);
  const std::vector<V3> fluid_v = random_points(fluid.size(), {-1, -1, -1}, {1, 1, 1}, 52);
  f.params.num_particles = static_cast<std::uint32_t>(fluid.size());
  f.params.num_colliders = 0;  // what colliders do to diffuse particles: tests/scene/test_whitewater.cpp
  REQUIRE(f.params.cell_size >= f.params.h);  // the kernel's 27 cells hold everything within h
  // Sorted by cell, as the grid leaves the fluid; cell_start as its scan does (one past the last cell).
  std::vector<std::size_t> order(fluid.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return reference::cell_index(f.params, fluid[a]) < reference::cell_index(f.params, fluid[b]);
  });
  std::vector<V3> sorted_x, sorted_v;
  std::vector<std::uint32_t> per_cell(f.params.num_cells + 1, 0);
  for (std::size_t i : order) {
    sorted_x.push_back(fluid[i]);
    sorted_v.push_back(fluid_v[i]);
    ++per_cell[reference::cell_index(f.params, fluid[i])];
  }
  const std::vector<std::uint32_t> cell_start = reference::exclusive_scan(per_cell);

  PbfWhitewater w = test_whitewater(f.ref, 450);
  const std::uint32_t count = 400, slots = w.capacity + 1;
  std::vector<reference::WhiteParticle> white(count);
  const std::vector<V3> wx = random_points(count, {0, 0, 0}, {0.6, 0.5, 0.4}, 53),
                        wv = random_points(count, {-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5}, 54);
  std::mt19937 rng(55);
  std::uniform_real_distribution<float> age(0.0f, 6.0f * w.lifetime);
  for (std::uint32_t k = 0; k < count; ++k) {
    white[k].x = wx[k];
    white[k].v = wv[k];
    white[k].age = age(rng);
    white[k].id = 7000 + 3 * k;
  }
  // A few at each wall, on their way out.
  for (std::uint32_t k = 0; k < 12; ++k) {
    const int a = k % 3;
    white[k].x[a] = (k % 2) ? float(f.walls.max[a] - 0.002) : float(f.walls.min[a] + 0.002);
    white[k].v[a] = (k % 2) ? 1.0 : -1.0;
  }
  std::vector<float> white_x4(4 * w.capacity, 0.0f), white_v4(4 * w.capacity, 0.0f);
  std::vector<std::uint32_t> white_ids(w.capacity, 0);
  for (std::uint32_t k = 0; k < count; ++k) {
    for (int a = 0; a < 3; ++a) {
      white_x4[4 * k + a] = static_cast<float>(white[k].x[a]);
      white_v4[4 * k + a] = static_cast<float>(white[k].v[a]);
    }
    white_x4[4 * k + 3] = static_cast<float>(white[k].age);
    white_v4[4 * k + 3] = 1.0f;  // last step's type: the kernel classifies afresh
    white_ids[k] = white[k].id;
  }
  cl::Buffer params = upload_params(f.params), settings = upload_whitewater(w), cells = upload(cell_start),
             pos = upload(to_float4(sorted_x)), vel = upload(to_float4(sorted_v)),
             state = upload(std::vector<std::uint32_t>{count, 0, 0, 0}), wxb = upload(white_x4), wvb = upload(white_v4),
             wid = upload(white_ids), alive = upload(std::vector<std::uint32_t>(slots, 7u));
  run(whitewater_kernels().advect_whitewater(params, settings, cells, pos, vel, state, wxb, wvb, wid, slots, alive,
                                             f.resting_solids()),
      slots);
  const std::vector<float> gx = download<float>(wxb, 4 * w.capacity), gv = download<float>(wvb, 4 * w.capacity);
  const std::vector<std::uint32_t> galive = download<std::uint32_t>(alive, slots);
  const std::vector<reference::WhiteParticle> want =
      reference::advect_whitewater(f.params, w, fluid, fluid_v, white, f.walls.min, f.walls.max);

  std::vector<V3> got_move, want_move, got_v, want_v;
  std::size_t types[3] = {0, 0, 0}, left = 0, foam_dissolved = 0, too_old = 0, stays = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    INFO("diffuse particle " << k << " at " << white[k].x[0] << ", " << white[k].x[1] << ", " << white[k].x[2]
                             << ": type " << gv[4 * k + 3] << " want " << want[k].type << ", alive " << galive[k]
                             << " want " << want[k].alive << ", age " << gx[4 * k + 3] << " want " << want[k].age);
    REQUIRE(gv[4 * k + 3] == static_cast<float>(want[k].type));
    REQUIRE(galive[k] == (want[k].alive ? 1u : 0u));
    REQUIRE(gx[4 * k + 3] == Approx(want[k].age).epsilon(1e-6));
    got_move.push_back(minus({gx[4 * k], gx[4 * k + 1], gx[4 * k + 2]}, white[k].x));
    want_move.push_back(minus(want[k].x, white[k].x));
    got_v.push_back({gv[4 * k], gv[4 * k + 1], gv[4 * k + 2]});
    want_v.push_back(want[k].v);
    ++types[want[k].type];
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && want[k].x[a] > f.walls.min[a] && want[k].x[a] < f.walls.max[a];
    left += !inside;
    foam_dissolved += inside && want[k].type == 1 && !want[k].alive && want[k].age <= 5 * w.lifetime;
    too_old += inside && want[k].type != 1 && !want[k].alive;
    stays += want[k].alive;
  }
  check_vectors(got_v, want_v, 1e-4);
  check_vectors(got_move, want_move, 1e-4);
  INFO("spray " << types[0] << ", foam " << types[1] << ", bubbles " << types[2] << "; left the domain " << left
                << ", foam dissolved " << foam_dissolved << ", past five lifetimes " << too_old << ", stay " << stays);
  CHECK(types[0] > 20);
  CHECK(types[1] > 20);
  CHECK(types[2] > 20);
  CHECK(left >= 12);
  CHECK(foam_dissolved > 5);
  CHECK(too_old > 5);
  CHECK(stays > count / 3);
  for (std::uint32_t k = count; k < slots; ++k) {
    INFO("slot " << k);
    REQUIRE(galive[k] == 0);
  }
}

TEST_CASE("compact_whitewater keeps the flagged particles in order; set_whitewater_count counts them",
          "[whitewater][compact]") {
  const std::uint32_t capacity = 300, slots = capacity + 1;
  const std::uint32_t count = GENERATE(0u, 1u, 257u, 300u);
  std::mt19937 rng(count + 61);
  std::vector<std::uint32_t> flags(slots, 0);
  for (std::uint32_t k = 0; k < count; ++k) flags[k] = rng() % 10 < 6;
  if (count > 0) flags[count - 1] = 1;
  if (count > 100) {
    flags[0] = 1;
    for (std::uint32_t k = 40; k < 60; ++k) flags[k] = 0;  // a run of gone ones
  }
  std::vector<float> x4(4 * capacity), v4(4 * capacity);
  for (std::size_t k = 0; k < x4.size(); ++k) {
    x4[k] = static_cast<float>(k) * 0.25f;
    v4[k] = -static_cast<float>(k);
  }
  std::vector<std::uint32_t> ids(capacity);
  for (std::uint32_t k = 0; k < capacity; ++k) ids[k] = 9000 + 5 * k;
  constexpr float sentinel = 123.0f;
  cl::Buffer state = upload(std::vector<std::uint32_t>{count, 777, 3, 0}), offsets = upload(flags),
             xb = upload(x4), vb = upload(v4), idb = upload(ids),
             x_out = upload(std::vector<float>(4 * capacity, sentinel)),
             v_out = upload(std::vector<float>(4 * capacity, sentinel)),
             id_out = upload(std::vector<std::uint32_t>(capacity, 0xFFFFFFFFu));
  PrefixSum scan(device(), slots);  // as the solver scans the alive flags
  scan.enqueue(offsets);
  REQUIRE(download<std::uint32_t>(offsets, slots) == reference::exclusive_scan(flags));
  run(whitewater_kernels().compact_whitewater(state, offsets, xb, vb, idb, x_out, v_out, id_out), capacity);
  run(whitewater_kernels().set_whitewater_count(offsets, slots, state), 1);
  std::vector<std::uint32_t> kept;
  for (std::uint32_t k = 0; k < count; ++k)
    if (flags[k]) kept.push_back(k);
  const std::vector<std::uint32_t> got_state = download<std::uint32_t>(state, 4);
  CHECK(got_state[0] == kept.size());
  CHECK(got_state[1] == 777);
  CHECK(got_state[2] == 3);
  const std::vector<float> gx = download<float>(x_out, 4 * capacity), gv = download<float>(v_out, 4 * capacity);
  const std::vector<std::uint32_t> gid = download<std::uint32_t>(id_out, capacity);
  for (std::uint32_t to = 0; to < capacity; ++to) {
    INFO("slot " << to << " of " << kept.size() << " kept");
    if (to < kept.size()) {
      const std::uint32_t from = kept[to];
      REQUIRE(gid[to] == ids[from]);
      for (int a = 0; a < 4; ++a) {
        REQUIRE(gx[4 * to + a] == x4[4 * from + a]);
        REQUIRE(gv[4 * to + a] == v4[4 * from + a]);
      }
    } else {
      REQUIRE(gid[to] == 0xFFFFFFFFu);
      for (int a = 0; a < 4; ++a) {
        REQUIRE(gx[4 * to + a] == sentinel);
        REQUIRE(gv[4 * to + a] == sentinel);
      }
    }
  }
}
