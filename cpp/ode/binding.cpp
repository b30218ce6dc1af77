// nanobind module truss._odecore: the compiled fast path of truss.dynamics.
//
// Python-facing wrapper: truss/dynamics/_fast.py (validation with ParameterError, unit
// conversion, initial states). Errors: std::invalid_argument -> ValueError for bad input,
// std::runtime_error -> RuntimeError for integration failures (step-size underflow, too many
// steps, a root of the dense output not located). Natural time throughout (see protocol.h).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "models.h"
#include "protocol.h"
#include "test_models.h"

namespace nb = nanobind;
using namespace nb::literals;
using namespace vmt::ode;

namespace {

using CArr1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using CArr2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using OutArr2 = nb::ndarray<nb::numpy, double, nb::ndim<2>>;

MuLaw parse_law(const std::string& s) {
  if (s == "linear") return MuLaw::linear;
  if (s == "ramp") return MuLaw::ramp;
  throw std::invalid_argument("mu law must be 'linear' or 'ramp' (got '" + s + "')");
}

Window parse_window(const std::string& s) {
  if (s == "to-snap") return Window::to_snap;
  if (s == "through-snap") return Window::through_snap;
  if (s == "interval") return Window::interval;
  if (s == "first-stroke") return Window::first_stroke;
  if (s == "unstable-region") return Window::unstable_region;
  if (s == "to-zero") return Window::to_zero;
  throw std::invalid_argument(
      "window must be 'first-stroke', 'unstable-region', 'to-zero', 'to-snap', 'through-snap' "
      "or 'interval' (got '" +
      s + "')");
}

OutArr2 new_array(size_t rows, size_t cols) {
  double* data = new double[rows * cols > 0 ? rows * cols : 1];
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return OutArr2(data, {rows, cols}, owner);
}

template <class M>
void check_sizes(const char* what, size_t got, size_t want) {
  if (got != want)
    throw std::invalid_argument(std::string(what) + " must have " + std::to_string(want) +
                                " entries for this model (got " + std::to_string(got) + ")");
}

nb::dict run_one(const std::string& model, CArr1 y0, CArr1 params, double mu0, double rate,
                 const std::string& law, double t_ramp, double t_end, const std::string& window,
                 double t_after, double window_start, double window_end, double rtol,
                 double atol, double max_step, double b1, double b2, double b3, long max_steps,
                 double fixed_step, bool record) {
  RunConfig cfg;
  cfg.protocol.law = parse_law(law);
  cfg.protocol.mu0 = mu0;
  cfg.protocol.rate = rate;
  cfg.protocol.t_ramp = t_ramp;
  cfg.t_end = t_end;
  cfg.window = parse_window(window);
  cfg.t_after = t_after;
  cfg.window_start = window_start;
  cfg.window_end = window_end;
  cfg.rtol = rtol;
  cfg.atol = atol;
  cfg.max_step = max_step;
  cfg.b1 = b1;
  cfg.b2 = b2;
  cfg.b3 = b3;
  cfg.max_steps = max_steps;
  cfg.fixed_step = fixed_step;
  return visit_model(model, [&](auto tag) {
    using M = typename decltype(tag)::type;
    check_sizes<M>("y0", y0.shape(0), M::N);
    check_sizes<M>("params", params.shape(0), M::NP);
    RunResult r;
    auto yf = new_array(1, M::N);
    std::vector<double> rec_t, rec_y;
    {
      nb::gil_scoped_release release;
      ProtocolRun<M> run(y0.data(), params.data(), cfg);
      r = record ? run.run(yf.data(), &rec_t, &rec_y) : run.run(yf.data());
    }
    nb::dict d;
    d["snapped"] = r.snapped;
    d["t_snap"] = r.t_snap;
    d["mu_snap"] = r.mu_snap;
    d["max_abs_psi_a"] = r.max_abs_psi_a;
    d["psi_a_at_max"] = r.psi_a_at_max;
    d["t_max"] = r.t_max;
    d["f_min"] = r.f_min;
    d["t_fmin"] = r.t_fmin;
    d["psi_s_at_fmin"] = r.psi_s_at_fmin;
    d["t_final"] = r.t_final;
    d["mu_final"] = r.mu_final;
    d["nstep"] = r.nstep;
    d["nfev"] = r.nfev;
    d["nreject"] = r.nreject;
    d["window_end"] = r.window_end;
    d["y_final"] = yf;
    if (record) {
      const size_t m = rec_t.size();
      auto ta = new_array(1, m);
      auto ya = new_array(m, M::N);
      std::copy(rec_t.begin(), rec_t.end(), ta.data());
      std::copy(rec_y.begin(), rec_y.end(), ya.data());
      d["t"] = ta;
      d["y"] = ya;
    }
    return d;
  });
}

// Many cases, run on n_threads threads with the GIL released. Per-case inputs are rows of
// C-contiguous float64 arrays (no copies); the output is one (n, n_fields + N) array whose
// columns are result_fields() followed by the final state.
OutArr2 run_batch(const std::string& model, CArr2 y0, CArr2 params, CArr1 mu0, CArr1 rate,
                  CArr1 t_ramp, CArr1 t_end, CArr1 t_after, CArr2 fcoef, const std::string& law,
                  const std::string& window, double window_start, double window_end,
                  double rtol, double atol, double max_step, long max_steps, int n_threads) {
  const MuLaw mlaw = parse_law(law);
  const Window win = parse_window(window);
  const size_t n = y0.shape(0);
  auto same = [n](const char* what, size_t got) {
    if (got != n)
      throw std::invalid_argument(std::string(what) + " must have " + std::to_string(n) +
                                  " rows, one per case (got " + std::to_string(got) + ")");
  };
  same("params", params.shape(0));
  same("mu0", mu0.shape(0));
  same("rate", rate.shape(0));
  same("t_ramp", t_ramp.shape(0));
  same("t_end", t_end.shape(0));
  same("t_after", t_after.shape(0));
  same("fcoef", fcoef.shape(0));
  if (fcoef.shape(1) != 3) throw std::invalid_argument("fcoef must have 3 columns (b1, b2, b3)");
  if (n_threads < 1) throw std::invalid_argument("n_threads must be >= 1");
  return visit_model(model, [&](auto tag) {
    using M = typename decltype(tag)::type;
    check_sizes<M>("y0 columns", y0.shape(1), M::N);
    check_sizes<M>("params columns", params.shape(1), M::NP);
    const int nf = n_result_fields;
    auto out = new_array(n, nf + M::N);
    double* od = out.data();
    const double *py0 = y0.data(), *pp = params.data(), *pmu0 = mu0.data(),
                 *prate = rate.data(), *pramp = t_ramp.data(), *pend = t_end.data(),
                 *pafter = t_after.data(), *pf = fcoef.data();
    auto config = [&](size_t i) {
      RunConfig c;
      c.protocol.law = mlaw;
      c.protocol.mu0 = pmu0[i];
      c.protocol.rate = prate[i];
      c.protocol.t_ramp = pramp[i];
      c.t_end = pend[i];
      c.window = win;
      c.t_after = pafter[i];
      c.window_start = window_start;
      c.window_end = window_end;
      c.rtol = rtol;
      c.atol = atol;
      c.max_step = max_step;
      c.b1 = pf[3 * i];
      c.b2 = pf[3 * i + 1];
      c.b3 = pf[3 * i + 2];
      c.max_steps = max_steps;
      return c;
    };
    // Validate every case before starting threads, so bad input is a ValueError naming it.
    for (size_t i = 0; i < n; ++i) {
      try {
        validate(config(i));
        for (int k = 0; k < M::N; ++k)
          if (!std::isfinite(py0[i * M::N + k]))
            throw std::invalid_argument("initial state component " + std::to_string(k) +
                                        " must be finite (got " + fmt(py0[i * M::N + k]) + ")");
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("case " + std::to_string(i) + ": " + e.what());
      }
    }
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    std::mutex err_mutex;
    size_t err_case = n;
    std::string err_msg;
    bool err_invalid = false;
    auto worker = [&]() {
      constexpr size_t chunk = 16;
      for (;;) {
        const size_t start = next.fetch_add(chunk);
        if (start >= n || failed.load()) return;
        const size_t stop = std::min(n, start + chunk);
        for (size_t i = start; i < stop; ++i) {
          try {
            ProtocolRun<M> run(py0 + i * M::N, pp + i * M::NP, config(i));
            double* row = od + i * (nf + M::N);
            RunResult r = run.run(row + nf);
            to_row(r, row);
          } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(err_mutex);
            if (i < err_case) {
              err_case = i;
              err_msg = e.what();
              err_invalid = dynamic_cast<const std::invalid_argument*>(&e) != nullptr;
            }
            failed.store(true);
            return;
          }
        }
      }
    };
    {
      nb::gil_scoped_release release;
      const int nt = static_cast<int>(std::min<size_t>(static_cast<size_t>(n_threads),
                                                       std::max<size_t>(n / 16, 1)));
      if (nt <= 1) {
        worker();
      } else {
        std::vector<std::thread> pool;
        pool.reserve(nt);
        for (int k = 0; k < nt; ++k) pool.emplace_back(worker);
        for (auto& th : pool) th.join();
      }
    }
    if (failed.load()) {
      const std::string msg = "case " + std::to_string(err_case) + ": " + err_msg;
      if (err_invalid) throw std::invalid_argument(msg);
      throw std::runtime_error(msg);
    }
    return out;
  });
}

// TEST-ONLY: integrate a closed-form test problem ("harmonic", "airy") from t0 to t1 and return
// the dense output at the points t_eval (each must lie in [t0, t1], sorted), the final state and
// the step and evaluation counts.
template <class M>
nb::tuple solve_test_impl(CArr1 y0, CArr1 params, double t0, double t1, CArr1 t_eval,
                          double rtol, double atol, double fixed_step) {
  check_sizes<M>("y0", y0.shape(0), M::N);
  check_sizes<M>("params", params.shape(0), M::NP);
  if (!(t1 > t0)) throw std::invalid_argument("t1 must be > t0");
  struct Rhs {
    const double* p;
    void operator()(double t, const double* y, double* d) { M::rhs(t, y, p, d); }
  } rhs{params.data()};
  const size_t m = t_eval.shape(0);
  const double* te = t_eval.data();
  for (size_t k = 0; k < m; ++k) {
    if (!(te[k] >= t0 && te[k] <= t1) || (k > 0 && te[k] < te[k - 1]))
      throw std::invalid_argument("t_eval must be sorted and inside [t0, t1]");
  }
  auto out = new_array(m, M::N);
  auto yf = new_array(1, M::N);
  Dop853<M::N, Rhs> ode(rhs, t0, y0.data(), t1, rtol, atol,
                        std::numeric_limits<double>::infinity(), fixed_step);
  size_t k = 0;
  while (k < m && te[k] <= t0) {
    for (int i = 0; i < M::N; ++i) out.data()[k * M::N + i] = y0.data()[i];
    ++k;
  }
  while (!ode.finished()) {
    ode.step();
    while (k < m && te[k] <= ode.t) {
      ode.prepare_dense();
      ode.interp_all(te[k], out.data() + k * M::N);
      ++k;
    }
  }
  for (int i = 0; i < M::N; ++i) yf.data()[i] = ode.y[i];
  return nb::make_tuple(out, yf, ode.nstep, ode.nfev);
}

}  // namespace

NB_MODULE(_odecore, m) {
  m.doc() =
      "Compiled DOP853 integration of the truss unloading experiments (natural time units). "
      "Use truss.dynamics.integrate_fast / integrate_fast_batch rather than this module.";
  m.def("abi_version", []() { return 2; });
  m.def("models", &model_names, "Names of the compiled-in models.");
  m.def(
      "result_fields",
      []() {
        std::vector<std::string> v(result_fields, result_fields + n_result_fields);
        return v;
      },
      "Column names of run_batch's output (followed by the final state's components).");
  m.def(
      "model_sizes",
      [](const std::string& model) {
        return visit_model(model, [](auto tag) {
          using M = typename decltype(tag)::type;
          return nb::make_tuple(M::N, M::NP);
        });
      },
      "model"_a, "(number of states, number of parameters) of a compiled-in model.");
  m.def(
      "_observe",
      [](const std::string& model, CArr1 y, CArr1 params) {
        return visit_model(model, [&](auto tag) {
          using M = typename decltype(tag)::type;
          check_sizes<M>("y", y.shape(0), M::N);
          check_sizes<M>("params", params.shape(0), M::NP);
          double obs[4];
          M::observe(y.data(), params.data(), obs);
          return nb::make_tuple(obs[0], obs[1], obs[2], obs[3]);
        });
      },
      "model"_a, "y"_a, "params"_a,
      "TEST-ONLY: (psi_s, psi_a, dpsi_s, dpsi_a) of a model state, as the C++ core sees them.");
  m.def(
      "_rhs",
      [](const std::string& model, double t, CArr1 y, CArr1 params) {
        return visit_model(model, [&](auto tag) {
          using M = typename decltype(tag)::type;
          check_sizes<M>("y", y.shape(0), M::N);
          check_sizes<M>("params", params.shape(0), M::NP);
          auto out = new_array(1, M::N);
          M::rhs(t, y.data(), params.data(), out.data());
          return out;
        });
      },
      "model"_a, "t"_a, "y"_a, "params"_a,
      "TEST-ONLY: the compiled-in generated right-hand side at one point.");
  m.def("run", &run_one, "model"_a, "y0"_a, "params"_a, nb::kw_only(), "mu0"_a, "rate"_a,
        "law"_a = "linear", "t_ramp"_a = 0.0, "t_end"_a, "window"_a = "through-snap",
        "t_after"_a = 0.0, "window_start"_a = 0.0, "window_end"_a = 0.0, "rtol"_a = 1e-10, "atol"_a = 1e-12,
        "max_step"_a = std::numeric_limits<double>::infinity(), "b1"_a = 0.0, "b2"_a = 0.0,
        "b3"_a = 0.0, "max_steps"_a = 1000000L, "fixed_step"_a = 0.0, "record"_a = false,
        "Run one unloading experiment; returns a dict (natural time units). record=True adds "
        "the accepted step points 't' (1, m) and 'y' (m, N) up to the end of the run (t_final).");
  m.def("run_batch", &run_batch, "model"_a, "y0"_a, "params"_a, "mu0"_a, "rate"_a, "t_ramp"_a,
        "t_end"_a, "t_after"_a, "fcoef"_a, nb::kw_only(), "law"_a = "linear",
        "window"_a = "through-snap", "window_start"_a = 0.0, "window_end"_a = 0.0,
        "rtol"_a = 1e-10, "atol"_a = 1e-12,
        "max_step"_a = std::numeric_limits<double>::infinity(), "max_steps"_a = 1000000L,
        "n_threads"_a = 1,
        "Run many experiments on n_threads threads (GIL released); returns an (n, k) array.");
  m.def(
      "_solve_test",
      [](const std::string& name, CArr1 y0, CArr1 params, double t0, double t1, CArr1 t_eval,
         double rtol, double atol, double fixed_step) {
        if (name == "harmonic")
          return solve_test_impl<testing::Harmonic>(y0, params, t0, t1, t_eval, rtol, atol,
                                                    fixed_step);
        if (name == "airy")
          return solve_test_impl<testing::Airy>(y0, params, t0, t1, t_eval, rtol, atol,
                                                fixed_step);
        if (name == "blowup")
          return solve_test_impl<testing::Blowup>(y0, params, t0, t1, t_eval, rtol, atol,
                                                  fixed_step);
        throw std::invalid_argument(
            "test problem must be 'harmonic', 'airy' or 'blowup' (got '" + name + "')");
      },
      "name"_a, "y0"_a, "params"_a, "t0"_a, "t1"_a, "t_eval"_a, "rtol"_a = 1e-10,
      "atol"_a = 1e-12, "fixed_step"_a = 0.0,
      "TEST-ONLY: integrate a closed-form test problem; returns (y(t_eval), y(t1), nstep, "
      "nfev).");
}
