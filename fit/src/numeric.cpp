#include "numeric.hpp"

#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_multimin.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_expint.h>
#include <gsl/gsl_sf_gamma.h>

#include <algorithm>

namespace fragkit::fit::detail {

std::string csv_number(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.10g}", v);
}

std::string csv_quoted(const std::string& s) {
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += ch;
  }
  return q + "\"";
}

double log_int_exp(double s, double L) {
  double y = s * L;
  if (std::abs(y) < 1e-8) return std::log(L) + y / 2;
  if (s > 0) return y + std::log(-std::expm1(-y)) - std::log(s);
  return std::log(-std::expm1(y)) - std::log(-s);
}

double mean_u_bounded(double s, double L) {
  double y = s * L / 2;
  if (std::abs(y) < 1e-4) return L / 2 + s * L * L / 12 - s * s * s * L * L * L * L / 720;
  return L / 2 * (1 + 1 / std::tanh(y)) - 1 / s;
}

double var_u_bounded(double s, double L) {
  double y = s * L / 2;
  if (std::abs(y) < 1e-3) return L * L / 12 - s * s * L * L * L * L / 240;
  if (std::abs(y) > 350) return 1 / (s * s);
  double sh = std::sinh(y);
  return 1 / (s * s) - L * L / (4 * sh * sh);
}

double cdf_u_bounded(double s, double u, double L) {
  if (u <= 0) return 0;
  if (u >= L) return 1;
  if (std::abs(s * L) < 1e-10) return u / L;
  if (s > 0) return std::exp(s * (u - L)) * std::expm1(-s * u) / std::expm1(-s * L);
  return std::expm1(s * u) / std::expm1(s * L);
}

double gamma_upper(double a, double x) {
  gsl_sf_result r;
  if (a > 0 || x >= 1) return gsl_sf_gamma_inc_e(a, x, &r) == GSL_SUCCESS ? r.val : NAN;
  int k = static_cast<int>(std::ceil(-a));
  double b = a + k;
  int st = std::abs(b) < 1e-12 ? gsl_sf_expint_E1_e(x, &r) : gsl_sf_gamma_inc_e(b, x, &r);
  if (st != GSL_SUCCESS) return NAN;
  double g = r.val;
  if (std::abs(b) < 1e-12) b = 0;
  for (int j = k - 1; j >= 0; --j) {
    double aj = a + j;
    if (std::abs(aj) < 1e-12) {
      if (gsl_sf_expint_E1_e(x, &r) != GSL_SUCCESS) return NAN;
      g = r.val;
      continue;
    }
    g = (g - std::exp(aj * std::log(x) - x)) / aj;
  }
  return g;
}

namespace {
double call1(double x, void* p) {
  return (*static_cast<const std::function<double(double)>*>(p))(x);
}
double call2(const gsl_vector* v, void* p) {
  return (*static_cast<const std::function<double(double, double)>*>(p))(gsl_vector_get(v, 0),
                                                                         gsl_vector_get(v, 1));
}
}  // namespace

bool brent_root(const std::function<double(double)>& f, double lo, double hi, double& root) {
  gsl_function F{&call1, const_cast<std::function<double(double)>*>(&f)};
  gsl_root_fsolver* solver = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (!solver) return false;
  bool ok = gsl_root_fsolver_set(solver, &F, lo, hi) == GSL_SUCCESS;
  int status = GSL_CONTINUE;
  for (int it = 0; ok && status == GSL_CONTINUE && it < 200; ++it) {
    if (gsl_root_fsolver_iterate(solver) != GSL_SUCCESS) {
      ok = false;
      break;
    }
    status = gsl_root_test_interval(gsl_root_fsolver_x_lower(solver),
                                    gsl_root_fsolver_x_upper(solver), 1e-13, 1e-12);
  }
  root = gsl_root_fsolver_root(solver);
  gsl_root_fsolver_free(solver);
  return ok && status == GSL_SUCCESS;
}

bool brent_min(const std::function<double(double)>& f, double lo, double guess, double hi,
               double& xmin) {
  // GSL requires f(guess) below both ends (else an error, which aborts under GSL's default
  // handler): check here, so every caller gets false instead.
  const double fg = f(guess);
  if (!(fg < f(lo) && fg < f(hi))) return false;
  gsl_function F{&call1, const_cast<std::function<double(double)>*>(&f)};
  gsl_min_fminimizer* m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
  if (!m) return false;
  bool ok = gsl_min_fminimizer_set(m, &F, guess, lo, hi) == GSL_SUCCESS;
  int status = GSL_CONTINUE;
  for (int it = 0; ok && status == GSL_CONTINUE && it < 200; ++it) {
    if (gsl_min_fminimizer_iterate(m) != GSL_SUCCESS) {
      ok = false;
      break;
    }
    status = gsl_min_test_interval(gsl_min_fminimizer_x_lower(m), gsl_min_fminimizer_x_upper(m),
                                   1e-7, 1e-7);  // a minimum is resolvable to ~sqrt(eps) only
  }
  xmin = gsl_min_fminimizer_x_minimum(m);
  gsl_min_fminimizer_free(m);
  return ok && status == GSL_SUCCESS;
}

bool minimize_grid(const std::function<double(double)>& f, double lo, double hi, int n, double& x,
                   bool& edge) {
  double best = INFINITY;
  int ib = -1;
  for (int i = 0; i <= n; ++i) {
    double v = f(lo + (hi - lo) * i / n);
    if (v < best) {
      best = v;
      ib = i;
    }
  }
  if (ib < 0 || !std::isfinite(best)) return false;
  double h = (hi - lo) / n;
  x = lo + h * ib;
  edge = ib == 0 || ib == n;
  if (edge) return true;
  double r = x;
  double fl = f(x - h), fr = f(x + h);
  if (best < fl && best < fr) {
    brent_min(f, x - h, x, x + h, r);
    if (f(r) <= best) x = r;
  }
  return true;
}

bool minimize_from(const std::function<double(double)>& f, double lo, double hi, double x0,
                   double h, double& x, bool& edge) {
  edge = false;
  x0 = std::clamp(x0, lo, hi);
  const double f0 = f(x0);
  if (!std::isfinite(f0) || f0 >= 1e299 || !(h > 0)) return false;
  double a = std::max(lo, x0 - h), b = std::min(hi, x0 + h);
  double fa = a < x0 ? f(a) : INFINITY, fb = b > x0 ? f(b) : INFINITY;
  if (fa >= 1e299 && fb >= 1e299) return false;  // only the start is finite: no direction
  if (fa < f0 && fb < f0) return false;          // not unimodal around x0
  double cur = x0, fc = f0, prev, next, fn, fprev, fnext;
  if (fa >= f0 && fb >= f0) {    // bracketed already
    if (x0 == lo || x0 == hi) {  // the minimum is on the bound
      x = x0;
      edge = true;
      return true;
    }
    prev = a;
    next = b;
    fprev = fa;
    fnext = fb;
  } else {
    const double dir = fb < f0 ? 1 : -1;
    prev = x0;
    fprev = f0;
    cur = dir > 0 ? b : a;
    fc = dir > 0 ? fb : fa;
    double step = h;
    for (;;) {
      if (cur == (dir > 0 ? hi : lo)) {  // went downhill up to the bound
        x = cur;
        edge = true;
        return true;
      }
      step *= 2;
      next = std::clamp(cur + dir * step, lo, hi);
      fn = f(next);
      if (!(fn < fc)) break;
      prev = cur;
      fprev = fc;
      cur = next;
      fc = fn;
    }
    fnext = fn;
    if (prev > next) {
      std::swap(prev, next);
      std::swap(fprev, fnext);
    }
  }
  // Brent needs f(cur) strictly below both ends (GSL reports an error otherwise, and aborts
  // in programs that keep GSL's default handler); on a flat end cur is the answer.
  double r = cur;
  if (fc < fprev && fc < fnext && brent_min(f, prev, cur, next, r) && f(r) <= fc) cur = r;
  x = cur;
  return true;
}

bool nelder_mead_2d(const std::function<double(double, double)>& f, double& x, double& y, double dx,
                    double dy, int& iterations) {
  gsl_multimin_function F{&call2, 2, const_cast<std::function<double(double, double)>*>(&f)};
  gsl_vector* start = gsl_vector_alloc(2);
  gsl_vector* step = gsl_vector_alloc(2);
  gsl_vector_set(start, 0, x);
  gsl_vector_set(start, 1, y);
  gsl_vector_set(step, 0, dx);
  gsl_vector_set(step, 1, dy);
  gsl_multimin_fminimizer* m = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, 2);
  bool ok = m && gsl_multimin_fminimizer_set(m, &F, start, step) == GSL_SUCCESS;
  int status = GSL_CONTINUE;
  iterations = 0;
  // Restart once from the first optimum: Nelder-Mead can stall on a ridge.
  for (int round = 0; ok && round < 2; ++round) {
    status = GSL_CONTINUE;
    for (int it = 0; status == GSL_CONTINUE && it < 3000; ++it, ++iterations) {
      if (gsl_multimin_fminimizer_iterate(m) != GSL_SUCCESS) break;
      status = gsl_multimin_test_size(gsl_multimin_fminimizer_size(m), 1e-9);
    }
    if (round == 0) {
      gsl_vector_memcpy(start, gsl_multimin_fminimizer_x(m));
      gsl_vector_set(step, 0, dx / 10);
      gsl_vector_set(step, 1, dy / 10);
      ok = gsl_multimin_fminimizer_set(m, &F, start, step) == GSL_SUCCESS;
    }
  }
  if (m) {
    x = gsl_vector_get(gsl_multimin_fminimizer_x(m), 0);
    y = gsl_vector_get(gsl_multimin_fminimizer_x(m), 1);
    gsl_multimin_fminimizer_free(m);
  }
  gsl_vector_free(start);
  gsl_vector_free(step);
  return ok && status == GSL_SUCCESS;
}

}  // namespace fragkit::fit::detail
