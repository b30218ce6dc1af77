// nanobind module truss._rodcore: the planar discrete-elastic-rod arch solver.
//
// The time loop runs entirely in C++ with the GIL released; results are returned as NumPy
// arrays that take ownership of the C++ buffers (no copies). C++ std::invalid_argument maps to
// Python ValueError and std::runtime_error to RuntimeError, each with its message.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <memory>
#include <utility>
#include <vector>

#include "arch.h"
#include "rod.h"

namespace nb = nanobind;
using namespace nb::literals;
using vmt::rod::Arch;
using vmt::rod::ArchConfig;
using vmt::rod::ArchResult;
using vmt::rod::Branch;
using vmt::rod::Rod;

namespace {

using Array1 = nb::ndarray<nb::numpy, double, nb::ndim<1>>;
using ArrayN = nb::ndarray<nb::numpy, double>;
using In1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

// Move a vector into a NumPy array of the given shape without copying its data.
ArrayN to_numpy(std::vector<double>&& v, std::initializer_list<size_t> shape) {
  auto* heap = new std::vector<double>(std::move(v));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  return ArrayN(heap->data(), shape.size(), shape.begin(), owner);
}

const double* checked(const In1& q, const Rod& rod) {
  if (static_cast<int>(q.shape(0)) != rod.ndof())
    throw std::invalid_argument("q must have 2 (n_nodes - 2) = " + std::to_string(rod.ndof()) + " entries (got " +
                                std::to_string(q.shape(0)) + ")");
  return q.data();
}

nb::dict result_dict(ArchResult&& r, int n_nodes) {
  nb::dict d;
  const size_t nt = r.t.size(), ns = r.shape_t.size();
  d["t"] = to_numpy(std::move(r.t), {nt});
  d["mu"] = to_numpy(std::move(r.mu), {nt});
  d["theta"] = to_numpy(std::move(r.theta), {nt});
  d["h"] = to_numpy(std::move(r.h), {nt});
  d["e_kin"] = to_numpy(std::move(r.e_kin), {nt});
  d["e_bend"] = to_numpy(std::move(r.e_bend), {nt});
  d["e_stretch"] = to_numpy(std::move(r.e_stretch), {nt});
  d["work"] = to_numpy(std::move(r.work), {nt});
  d["shapes"] = to_numpy(std::move(r.shapes), {ns, static_cast<size_t>(n_nodes), 2});
  d["shape_t"] = to_numpy(std::move(r.shape_t), {ns});
  d["q0"] = to_numpy(std::move(r.q0), {static_cast<size_t>(n_nodes), 2});
  d["static_residual"] = r.static_residual;
  d["static_iterations"] = r.static_iterations;
  d["theta0"] = r.theta0;
  d["h0"] = r.h0;
  d["snapped"] = r.snapped;
  d["t_snap"] = r.snapped ? nb::cast(r.t_snap) : nb::none();
  d["steps"] = r.steps;
  d["rejected"] = r.rejected;
  d["newton_iterations"] = r.newton_iterations;
  d["min_dt"] = r.min_dt;
  return d;
}

}  // namespace

NB_MODULE(_rodcore, m) {
  m.doc() = "Planar discrete elastic rod (Bergou et al.) for the clamped snapping arch; "
            "nondimensional units L = B = rhoA = 1.";
  m.attr("KD") = vmt::rod::KD;
  m.def("abi_version", []() { return 2; });

  nb::class_<Rod>(m, "Rod",
                  "Planar rod with N nodes, clamped ends (ghost nodes outside the span) and tangent "
                  "angles angle_left/angle_right (rad, counter-clockwise from +x) at the ends.")
      .def(nb::init<int, double, double, double>(), "n_nodes"_a, "extensibility"_a, "angle_left"_a,
           "angle_right"_a)
      .def_prop_ro("n_nodes", &Rod::n_nodes)
      .def_prop_ro("ndof", &Rod::ndof)
      .def_prop_ro("ell", &Rod::ell)
      .def_prop_ro("node_mass", &Rod::node_mass)
      .def("set_ends", &Rod::set_ends, "x_left"_a, "y_left"_a, "x_right"_a, "y_right"_a)
      .def(
          "energy",
          [](const Rod& r, In1 q) {
            vmt::rod::Energies e;
            if (!r.energy(checked(q, r), e)) throw std::runtime_error("kinked configuration (turning angle ~ pi)");
            return std::make_pair(e.bending, e.stretching);
          },
          "q"_a, "(bending, stretching) energies in units of B/L.")
      .def(
          "gradient",
          [](const Rod& r, In1 q) {
            std::vector<double> g(r.ndof());
            if (!r.gradient(checked(q, r), g.data())) throw std::runtime_error("kinked configuration");
            const size_t n = g.size();
            return to_numpy(std::move(g), {n});
          },
          "q"_a)
      .def(
          "hessian_band",
          [](const Rod& r, In1 q) {
            std::vector<double> ab;
            if (!r.hessian_upper_band(checked(q, r), ab)) throw std::runtime_error("kinked configuration");
            return to_numpy(std::move(ab), {static_cast<size_t>(vmt::rod::KD + 1), static_cast<size_t>(r.ndof())});
          },
          "q"_a, "Upper band (scipy.linalg.eig_banded order), shape (KD + 1, ndof).")
      .def(
          "positions",
          [](const Rod& r, In1 q) {
            std::vector<double> p(2 * r.n_nodes());
            r.positions(checked(q, r), p.data());
            return to_numpy(std::move(p), {static_cast<size_t>(r.n_nodes()), 2});
          },
          "q"_a);

  nb::class_<ArchConfig>(m, "ArchConfig", "Configuration of one arch experiment (nondimensional).")
      .def(nb::init<>())
      .def_rw("n_nodes", &ArchConfig::n_nodes)
      .def_rw("extensibility", &ArchConfig::extensibility)
      .def_rw("alpha", &ArchConfig::alpha)
      .def_rw("dalpha", &ArchConfig::dalpha)
      .def_rw("mu0", &ArchConfig::mu0)
      .def_rw("rate", &ArchConfig::rate)
      .def_rw("t_star", &ArchConfig::t_star)
      .def_rw("protocol", &ArchConfig::protocol)
      .def_rw("t_hold", &ArchConfig::t_hold)
      .def_rw("t_ramp", &ArchConfig::t_ramp)
      .def_rw("force", &ArchConfig::force)
      .def_rw("force_start", &ArchConfig::force_start)
      .def_rw("force_duration", &ArchConfig::force_duration)
      .def_rw("damping", &ArchConfig::damping)
      .def_rw("scheme", &ArchConfig::scheme)
      .def_rw("dt", &ArchConfig::dt)
      .def_rw("t_end", &ArchConfig::t_end)
      .def_rw("t_after_snap", &ArchConfig::t_after_snap)
      .def_rw("newton_rtol", &ArchConfig::newton_rtol)
      .def_rw("newton_atol", &ArchConfig::newton_atol)
      .def_rw("max_newton", &ArchConfig::max_newton)
      .def_rw("max_halvings", &ArchConfig::max_halvings)
      .def_rw("static_tol", &ArchConfig::static_tol)
      .def_rw("record_every", &ArchConfig::record_every)
      .def_rw("shape_times", &ArchConfig::shape_times)
      .def_rw("v0", &ArchConfig::v0)
      .def_rw("branch", &ArchConfig::branch);

  m.def(
      "run_arch",
      [](const ArchConfig& cfg) {
        ArchResult r;
        {
          nb::gil_scoped_release release;
          Arch arch(cfg);
          r = arch.run();
        }
        return result_dict(std::move(r), cfg.n_nodes);
      },
      "config"_a, "Prepare the equilibrium at mu0 and integrate the unloading (GIL released).");

  m.def(
      "equilibrium",
      [](const ArchConfig& cfg) {
        ArchResult r;
        std::vector<double> q, ab;
        int neg = 0;
        double xl = 0, xr = 0;
        {
          nb::gil_scoped_release release;
          Arch arch(cfg);
          q = arch.prepare_inverted(r);
          arch.set_ends_for_mu(cfg.mu0);
          neg = arch.negative_count(q);
          if (!arch.rod().hessian_upper_band(q.data(), ab))
            throw std::runtime_error("kinked equilibrium configuration: its Hessian is undefined");
          xl = arch.rod().x_left();
          xr = arch.rod().x_right();
          r.q0.resize(2 * cfg.n_nodes);
          arch.rod().positions(q.data(), r.q0.data());
        }
        const size_t n = q.size();
        nb::dict d;
        d["q"] = to_numpy(std::move(q), {n});
        d["positions"] = to_numpy(std::move(r.q0), {static_cast<size_t>(cfg.n_nodes), 2});
        d["hessian_band"] = to_numpy(std::move(ab), {static_cast<size_t>(vmt::rod::KD + 1), n});
        d["negative_eigenvalues"] = neg;
        d["residual"] = r.static_residual;
        d["iterations"] = r.static_iterations;
        d["theta"] = r.theta0;
        d["h"] = r.h0;
        d["x_left"] = xl;
        d["x_right"] = xr;
        return d;
      },
      "config"_a,
      "Static equilibrium at mu0 on config.branch (0 inverted, 1 natural); "
      "negative_eigenvalues is -1 where the inertia is undetermined (a zero LDL^T pivot).");

  m.def(
      "equilibrium_path",
      [](const ArchConfig& cfg, std::vector<double> mus, std::vector<double> q_start) {
        // Natural-parameter continuation along cfg.branch through the mu values in the given
        // order, each Newton solve starting from the previous solution (the first from q_start
        // if given, else from the shallow-arch shape at mus[0]). Stops at the first failure.
        std::vector<double> qs, hs, ths, res, negs, ok_mu;
        size_t n = 0;
        {
          nb::gil_scoped_release release;
          ArchConfig c = cfg;
          if (mus.empty()) throw std::invalid_argument("mus must not be empty");
          c.mu0 = mus[0];
          Arch arch(c);
          n = arch.ndof();
          std::vector<double> q;
          if (!q_start.empty()) {
            if (q_start.size() != n) throw std::invalid_argument("q_start has the wrong length");
            q = q_start;
          } else {
            q = arch.branch() == Branch::natural ? arch.natural_guess(mus[0]) : arch.inverted_guess(mus[0]);
          }
          for (double mu : mus) {
            arch.set_ends_for_mu(mu);
            std::vector<double> trial = q;
            double r;
            try {
              r = arch.static_solve(trial);
            } catch (const std::exception&) {
              break;
            }
            double th, h;
            arch.midpoint(trial.data(), th, h);
            const bool natural = arch.branch() == Branch::natural;
            if ((!natural && !(h < 0)) || (natural && !(h > 0))) break;
            q = trial;
            qs.insert(qs.end(), q.begin(), q.end());
            hs.push_back(h);
            ths.push_back(th);
            res.push_back(r);
            negs.push_back(arch.negative_count(q));
            ok_mu.push_back(mu);
          }
        }
        const size_t k = hs.size();
        nb::dict d;
        d["mu"] = to_numpy(std::move(ok_mu), {k});
        d["q"] = to_numpy(std::move(qs), {k, n});
        d["h"] = to_numpy(std::move(hs), {k});
        d["theta"] = to_numpy(std::move(ths), {k});
        d["residual"] = to_numpy(std::move(res), {k});
        d["negative_eigenvalues"] = to_numpy(std::move(negs), {k});
        return d;
      },
      "config"_a, "mus"_a, "q_start"_a = std::vector<double>{},
      "Continuation of static equilibria in mu (returns the converged prefix).");

  m.def("shallow_mu", &vmt::rod::shallow_mu, "tau"_a);
  m.def("shallow_fold_tau", &vmt::rod::shallow_fold_tau);
}
