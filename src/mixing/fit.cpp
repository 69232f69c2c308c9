#include "mixing/fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace bedmix::mixing {
namespace {

std::string number(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

/// M(t) = c - A exp(-lambda t) cos(omega t); `free_c` and `oscillating` say which of c and omega
/// are parameters (otherwise c = 1, omega = 0). Parameter order: [c,] A, lambda [, omega].
struct Model {
  bool free_c = false;
  bool oscillating = false;
  int parameters() const { return 2 + int(free_c) + int(oscillating); }
};

struct Unpacked {
  double c, A, lambda, omega;
};

Unpacked unpack(const Model& m, const Eigen::VectorXd& p) {
  Eigen::Index k = 0;
  Unpacked u{1.0, 0, 0, 0};
  if (m.free_c) u.c = p[k++];
  u.A = p[k++];
  u.lambda = p[k++];
  if (m.oscillating) u.omega = p[k++];
  return u;
}

struct FitResult {
  Eigen::VectorXd p;
  Eigen::MatrixXd covariance;
  double rss = std::numeric_limits<double>::infinity();
  bool converged = false;
  bool covariance_ok = false;
};

/// Residuals r_i = y_i - M(t_i) and the Jacobian of M (so that J^T r is the descent direction).
void evaluate(const Model& m, const Eigen::VectorXd& p, const std::vector<double>& t, const std::vector<double>& y,
              Eigen::VectorXd& r, Eigen::MatrixXd* jacobian) {
  const Unpacked u = unpack(m, p);
  const auto n = static_cast<Eigen::Index>(t.size());
  r.resize(n);
  if (jacobian) jacobian->resize(n, m.parameters());
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ti = t[static_cast<std::size_t>(i)];
    const double e = std::exp(-u.lambda * ti);
    const double cs = m.oscillating ? std::cos(u.omega * ti) : 1.0;
    r[i] = y[static_cast<std::size_t>(i)] - (u.c - u.A * e * cs);
    if (jacobian) {
      Eigen::Index k = 0;
      if (m.free_c) (*jacobian)(i, k++) = 1.0;
      (*jacobian)(i, k++) = -e * cs;               // dM/dA
      (*jacobian)(i, k++) = u.A * ti * e * cs;     // dM/dlambda
      if (m.oscillating) (*jacobian)(i, k++) = u.A * e * ti * std::sin(u.omega * ti);  // dM/domega
    }
  }
}

/// Levenberg-Marquardt (Marquardt's scaling of the damping by diag(J^T J)): each step solves
/// (J^T J + mu D) delta = J^T r by LDL^T (2 to 4 parameters, always positive definite).
FitResult levenberg_marquardt(const Model& m, Eigen::VectorXd p, const std::vector<double>& t,
                              const std::vector<double>& y) {
  FitResult out;
  const Eigen::Index np = m.parameters();
  const auto n = static_cast<Eigen::Index>(t.size());
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  evaluate(m, p, t, y, r, &jac);
  double rss = r.squaredNorm();
  if (!std::isfinite(rss)) return out;
  double mu = 1e-3;
  double rss_window = rss;  // RSS 25 iterations ago: a slowly creeping fit (omega -> 0) is stopped
  for (int iteration = 0; iteration < 500; ++iteration) {
    if (iteration % 25 == 24) {
      if (rss_window - rss <= 1e-9 * rss) {
        out.converged = true;
        break;
      }
      rss_window = rss;
    }
    // Marquardt's scaling by diag(J^T J), floored relative to its largest entry so that a
    // parameter the data barely constrain (omega -> 0) is still damped.
    const Eigen::VectorXd diag = jac.colwise().squaredNorm().transpose();
    const Eigen::VectorXd scale = diag.cwiseMax(1e-10 * diag.maxCoeff() + 1e-300);
    bool improved = false;
    const Eigen::MatrixXd normal = jac.transpose() * jac;
    const Eigen::VectorXd gradient = jac.transpose() * r;
    for (int attempt = 0; attempt < 40; ++attempt) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() += mu * scale;
      const Eigen::VectorXd delta = damped.ldlt().solve(gradient);
      const Eigen::VectorXd trial = p + delta;
      Eigen::VectorXd r_trial;
      evaluate(m, trial, t, y, r_trial, nullptr);
      const double rss_trial = r_trial.squaredNorm();
      if (std::isfinite(rss_trial) && rss_trial < rss) {
        const double relative = (rss - rss_trial) / std::max(rss, 1e-300);
        const double step = delta.norm() / (p.norm() + 1e-12);
        p = trial;
        rss = rss_trial;
        evaluate(m, p, t, y, r, &jac);
        mu = std::max(mu / 3.0, 1e-12);
        improved = true;
        if (relative < 1e-10 || step < 1e-10) out.converged = true;
        break;
      }
      mu *= 4.0;
      if (mu > 1e16) break;
    }
    if (!improved) {
      // No downhill step even with heavy damping: at a minimum (within rounding) if the
      // gradient is small there.
      const double gradient_norm = (jac.transpose() * r).norm();
      out.converged = gradient_norm <= 1e-8 * (jac.norm() * r.norm() + 1e-300) || rss < 1e-28;
      break;
    }
    if (out.converged) break;
  }
  out.p = p;
  out.rss = rss;
  const Eigen::MatrixXd normal = jac.transpose() * jac;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(normal);
  if (n > np && lu.isInvertible()) {
    out.covariance = lu.inverse() * (rss / static_cast<double>(n - np));
    out.covariance_ok = out.covariance.diagonal().minCoeff() >= 0 && out.covariance.allFinite();
  }
  return out;
}

/// Log-linear start for 1 - M = A exp(-lambda t): weighted least squares of ln(1 - M) on t with
/// weights (1 - M)^2 (the variance of ln y scales as 1/y^2).
std::pair<double, double> log_linear_start(const std::vector<double>& t, const std::vector<double>& y, double c) {
  double sw = 0, st = 0, sl = 0, stt = 0, stl = 0;
  const double ymax = [&] {
    double v = 0;
    for (double yi : y) v = std::max(v, c - yi);
    return v;
  }();
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double d = c - y[i];
    if (!(d > 0.02 * ymax)) continue;
    const double w = d * d;
    const double l = std::log(d);
    sw += w;
    st += w * t[i];
    sl += w * l;
    stt += w * t[i] * t[i];
    stl += w * t[i] * l;
  }
  const double span = t.back() - t.front();
  const double det = sw * stt - st * st;
  if (!(sw > 0) || !(std::abs(det) > 1e-300)) return {std::max(c - y.front(), 0.1), 3.0 / span};
  const double slope = (sw * stl - st * sl) / det;
  const double intercept = (sl - slope * st) / sw;
  double lambda = -slope;
  if (!(lambda > 0) || !std::isfinite(lambda)) lambda = 3.0 / span;
  return {std::exp(intercept), lambda};
}

/// The Nyquist angular frequency pi / (median sampling interval): above it an oscillation is
/// indistinguishable from an alias below it on (near-)uniform samples.
double nyquist(const std::vector<double>& t) {
  std::vector<double> dt(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) dt[i - 1] = t[i] - t[i - 1];
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return constants::pi / dt[dt.size() / 2];
}

FitResult best_of(const Model& m, const std::vector<Eigen::VectorXd>& starts, const std::vector<double>& t,
                  const std::vector<double>& y) {
  FitResult best;
  const double omega_max = nyquist(t);
  for (const Eigen::VectorXd& s : starts) {
    FitResult f = levenberg_marquardt(m, s, t, y);
    if (m.oscillating && f.p.size() > 0) {
      // Fold an aliased frequency back below Nyquist (cos is even and 2 omega_max-periodic on a
      // uniform grid), refit from there, and discard a fit that still sits above Nyquist.
      const Eigen::Index k = m.parameters() - 1;
      double w = std::fmod(std::abs(f.p[k]), 2.0 * omega_max);
      if (w > omega_max) w = 2.0 * omega_max - w;
      if (std::abs(w - std::abs(f.p[k])) > 1e-9 * omega_max) {
        Eigen::VectorXd folded = f.p;
        folded[k] = w;
        f = levenberg_marquardt(m, folded, t, y);
      }
      if (f.p.size() > 0) f.p[k] = std::abs(f.p[k]);
      if (f.p.size() == 0 || !(f.p[k] <= omega_max)) continue;
    }
    if (f.rss < best.rss * (1 - 1e-12) || (best.p.size() == 0 && std::isfinite(f.rss))) best = f;
  }
  return best;
}

// True when the last third of the curve still climbs: the least-squares slope over those points is
// positive by more than three of its standard errors (residual scatter about the line).
bool still_rising(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = t.size();
  const std::size_t m = n / 3;
  if (m < 4) return false;
  double st = 0, sy = 0;
  for (std::size_t i = n - m; i < n; ++i) st += t[i], sy += y[i];
  const double tm = st / static_cast<double>(m), ym = sy / static_cast<double>(m);
  double stt = 0, sty = 0;
  for (std::size_t i = n - m; i < n; ++i) stt += (t[i] - tm) * (t[i] - tm), sty += (t[i] - tm) * (y[i] - ym);
  if (!(stt > 0)) return false;
  const double slope = sty / stt;
  double rss = 0;
  for (std::size_t i = n - m; i < n; ++i) {
    const double r = y[i] - ym - slope * (t[i] - tm);
    rss += r * r;
  }
  const double slope_stderr = std::sqrt(rss / static_cast<double>(m - 2) / stt);
  return slope > 3.0 * slope_stderr;
}

FitResult fit_exponential(const std::vector<double>& t, const std::vector<double>& y) {
  const auto [A0, lambda0] = log_linear_start(t, y, 1.0);
  std::vector<Eigen::VectorXd> starts;
  for (double f : {1.0, 0.3, 3.0}) starts.push_back(Eigen::Vector2d(A0, lambda0 * f));
  return best_of(Model{false, false}, starts, t, y);
}

/// Angular frequencies suggested by the zero crossings of a sequence: crossings are half a
/// period apart.
std::vector<double> crossing_frequencies(const std::vector<double>& t, const std::vector<double>& v) {
  std::vector<double> crossings;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if ((v[i - 1] < 0) != (v[i] < 0) && v[i] != v[i - 1]) {
      crossings.push_back(t[i - 1] + (t[i] - t[i - 1]) * v[i - 1] / (v[i - 1] - v[i]));
    }
  }
  std::vector<double> out;
  if (crossings.size() >= 2) {
    const double half_period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
    if (half_period > 0) out.push_back(constants::pi / half_period);
  }
  if (crossings.size() == 1 && crossings[0] > 0) out.push_back(constants::pi / (2.0 * crossings[0]));  // first crossing at omega t = pi/2
  return out;
}

FitResult fit_oscillating(const std::vector<double>& t, const std::vector<double>& y, const FitResult& exponential) {
  const double span = t.back() - t.front();
  double A = exponential.p.size() ? exponential.p[0] : 1.0;
  double lambda = exponential.p.size() ? exponential.p[1] : 3.0 / span;
  std::vector<double> one_minus(y.size()), residual(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    one_minus[i] = 1.0 - y[i];
    residual[i] = y[i] - (1.0 - A * std::exp(-lambda * t[i]));
  }
  std::vector<double> omegas = crossing_frequencies(t, one_minus);
  for (double w : crossing_frequencies(t, residual)) omegas.push_back(w);
  for (double f : {0.5, 1.0, 2.0, 4.0, 8.0, 16.0}) omegas.push_back(2.0 * constants::pi * f / span);
  std::vector<Eigen::VectorXd> starts;
  starts.push_back(Eigen::Vector3d(A, lambda, 0.01 * constants::pi / span));  // next to the exponential optimum
  for (double w : omegas) starts.push_back(Eigen::Vector3d(A, lambda, w));
  if (std::abs(one_minus.front()) > 0.05) {  // for a strong oscillation the first point gives A better
    for (double w : crossing_frequencies(t, one_minus)) starts.push_back(Eigen::Vector3d(one_minus.front(), lambda, w));
  }
  return best_of(Model{false, true}, starts, t, y);
}

/// Regularised incomplete beta function I_x(a, b) by its continued fraction (modified Lentz).
double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  if (x > (a + 1) / (a + b + 2)) return 1.0 - incomplete_beta(b, a, 1.0 - x);
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x)) / a;
  const double tiny = 1e-300;
  double f = 1, c = 1, d = 0;
  for (int i = 0; i <= 400; ++i) {
    const int m = i / 2;
    double numerator;
    if (i == 0) {
      numerator = 1;
    } else if (i % 2 == 0) {
      numerator = (m * (b - m) * x) / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
    } else {
      numerator = -((a + m) * (a + b + m) * x) / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
    }
    d = 1.0 + numerator * d;
    if (std::abs(d) < tiny) d = tiny;
    d = 1.0 / d;
    c = 1.0 + numerator / c;
    if (std::abs(c) < tiny) c = tiny;
    const double cd = c * d;
    f *= cd;
    if (std::abs(1.0 - cd) < 1e-15) break;
  }
  return front * (f - 1.0);
}

/// Upper tail P(F > f) of the F distribution with (d1, d2) degrees of freedom.
double f_test_p_value(double f, double d1, double d2) {
  if (!(f > 0)) return 1.0;
  return incomplete_beta(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f));
}

double stderr_of(const FitResult& f, Eigen::Index k) {
  return f.covariance_ok ? std::sqrt(f.covariance(k, k)) : std::numeric_limits<double>::infinity();
}

void append(std::string& note, const std::string& text) {
  if (!note.empty()) note += "; ";
  note += text;
}

}  // namespace

double f_distribution_upper_tail(double f, double d1, double d2) { return f_test_p_value(f, d1, d2); }

MixingTime fit_mixing_time(std::span<const double> time, std::span<const double> index, FitModel model) {
  if (time.size() != index.size()) {
    throw Error("mixing-time fit: " + std::to_string(time.size()) + " times but " + std::to_string(index.size()) +
                    " index values", "fit_mixing_time", "give one index value per time");
  }
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (!std::isfinite(time[i]) || !std::isfinite(index[i])) {
      throw Error("mixing-time fit: point " + std::to_string(i) + " is not finite", "fit_mixing_time",
                  "remove non-finite points from the curve");
    }
    if (i > 0 && !(time[i] > time[i - 1])) {
      throw Error("mixing-time fit: times must increase (point " + std::to_string(i) + ")", "fit_mixing_time",
                  "sort the curve by time");
    }
  }
  MixingTime out;
  out.model = model == FitModel::oscillating ? FitModel::oscillating : FitModel::exponential;
  const std::size_t n = time.size();
  const std::size_t needed = model == FitModel::exponential ? 4 : 5;
  if (n < needed) {
    out.note = "too few points (" + std::to_string(n) + ") for the fit; at least " + std::to_string(needed) +
               " are needed, no t95";
    return out;
  }
  // Time since the first point (the reference frame): mixing times are durations.
  std::vector<double> t(n), y(index.begin(), index.end());
  for (std::size_t i = 0; i < n; ++i) t[i] = time[i] - time[0];
  const double span = t.back();

  for (std::size_t i = 0; i < n; ++i) {
    if (y[i] >= 0.95) {
      out.t_first_95 = i == 0 ? 0.0 : t[i - 1] + (t[i] - t[i - 1]) * (0.95 - y[i - 1]) / (y[i] - y[i - 1]);
      break;
    }
  }

  const FitResult exponential = fit_exponential(t, y);
  FitResult chosen = exponential;
  if (model != FitModel::exponential) {
    const FitResult oscillating = fit_oscillating(t, y, exponential);
    if (model == FitModel::oscillating) {
      chosen = oscillating;
    } else if (oscillating.p.size() && std::isfinite(oscillating.rss)) {
      // F-test of the nested models (omega = 0 gives the exponential one): keep the oscillating
      // model only when the residual reduction is significant at the 1% level.
      const double d2 = static_cast<double>(n - 3);
      const double f = (exponential.rss - oscillating.rss) / (oscillating.rss / d2);
      const double p = oscillating.rss > 0 ? f_test_p_value(f, 1.0, d2) : (exponential.rss > 0 ? 0.0 : 1.0);
      out.oscillation_p_value = p;
      // ... and only when the data reach the peak of the first overshoot (omega t = pi; M passes 1
      // at omega t = pi/2): an oscillating fit whose first overshoot lies beyond the last point
      // describes no oscillation in the data, only a slow start (cos(omega t) ~ 1 - (omega t)^2 /
      // 2), and its free-asymptote check is then degenerate (the "asymptote" is the midline of a
      // cosine of which the data show a quarter or half).
      const bool overshoot_seen = std::abs(oscillating.p[2]) * span >= std::numbers::pi;
      if (p < 0.01 && oscillating.converged && overshoot_seen) {
        chosen = oscillating;
        out.model = FitModel::oscillating;
      }
    }
  }
  const bool osc = out.model == FitModel::oscillating;
  if (chosen.p.size() == 0) {
    out.note = "the fit failed (no finite residual), no t95";
    return out;
  }
  out.A = chosen.p[0];
  out.lambda = chosen.p[1];
  out.omega = osc ? chosen.p[2] : 0.0;
  out.A_stderr = stderr_of(chosen, 0);
  out.lambda_stderr = stderr_of(chosen, 1);
  out.omega_stderr = osc ? stderr_of(chosen, 2) : 0.0;
  out.rms_residual = std::sqrt(chosen.rss / static_cast<double>(n));

  // Does the curve approach 1 at all? The same model with the asymptote c free.
  if (n >= static_cast<std::size_t>(Model{true, osc}.parameters()) + 1) {
    std::vector<Eigen::VectorXd> starts;
    const std::size_t tail = std::max<std::size_t>(n / 4, 1);
    double tail_mean = 0;
    for (std::size_t i = n - tail; i < n; ++i) tail_mean += y[i] / static_cast<double>(tail);
    for (double c : {1.0, tail_mean}) {
      Eigen::VectorXd s(Model{true, osc}.parameters());
      const auto [A0, lambda0] = log_linear_start(t, y, c);
      if (osc) {
        s << c, out.A, out.lambda, out.omega;
      } else {
        s << c, A0, lambda0;
      }
      starts.push_back(s);
      if (!osc) {
        Eigen::VectorXd s2(3);
        s2 << c, out.A, out.lambda;
        starts.push_back(s2);
      }
    }
    const FitResult free_fit = best_of(Model{true, osc}, starts, t, y);
    if (free_fit.p.size() && free_fit.covariance_ok) {
      out.free_asymptote = free_fit.p[0];
      out.free_asymptote_stderr = stderr_of(free_fit, 0);
    }
  }

  if (!chosen.converged) {
    append(out.note, "the fit did not converge, no t95");
    return out;
  }
  if (!chosen.covariance_ok) {
    append(out.note, "the fit parameters are not determined by the data (singular normal matrix), no t95");
    return out;
  }
  // A curve whose last quarter is mixed (mean at least 0.95) approaches 1 whatever a free
  // asymptote says.
  const std::size_t quarter = std::max<std::size_t>(n / 4, 1);
  double last_quarter = 0.0;
  for (std::size_t i = n - quarter; i < n; ++i) last_quarter += y[i] / static_cast<double>(quarter);
  if (last_quarter < 0.95 && out.free_asymptote && *out.free_asymptote < 0.95 &&
      1.0 - *out.free_asymptote > 3.0 * *out.free_asymptote_stderr) {
    if (still_rising(t, y)) {
      // A curve cut off while it still climbs: the free asymptote only extrapolates its last values.
      append(out.note, "the curve is still rising at the last point (" + number(y.back()) + " at " + number(span) +
                           " s from the first point; the fit's asymptote " + number(*out.free_asymptote) +
                           " is no estimate of where it goes): the data end too early for a t95; run longer");
      return out;
    }
    append(out.note, "the curve levels off at " + number(*out.free_asymptote) + " +- " + number(*out.free_asymptote_stderr) +
                         ", significantly below 1 and below 0.95: it does not approach 1, no t95");
    return out;
  }
  if (!(out.lambda > 0)) {
    append(out.note, "the fitted decay rate lambda = " + number(out.lambda) + " 1/s is not positive: the curve does not approach 1, no t95");
    return out;
  }
  if (out.lambda < 2.0 * out.lambda_stderr) {
    append(out.note, "the decay rate lambda = " + number(out.lambda) + " +- " + number(out.lambda_stderr) +
                         " 1/s is not significantly positive, no t95");
    return out;
  }
  if (!(out.A > 0.05)) {
    append(out.note, "the fitted amplitude A = " + number(out.A) +
                         " is at most 0.05: the curve is above 0.95 from the first point, no t95 can be resolved");
    return out;
  }
  const double t95 = std::log(out.A / 0.05) / out.lambda;  // eq 26
  if (t95 > 2.0 * span) {
    append(out.note, "t95 = " + number(t95) + " s would lie far beyond the data (" + number(span) +
                         " s from the first point), no t95");
    return out;
  }
  if (last_quarter < 0.95 && out.free_asymptote && 1.0 - *out.free_asymptote > 3.0 * *out.free_asymptote_stderr) {
    append(out.note, "caution: the curve levels off at " + number(*out.free_asymptote) + ", significantly below 1");
  }
  if (t95 > span) append(out.note, "caution: t95 is extrapolated beyond the last point");
  out.t95 = t95;
  // Delta method: t95 = ln(A/0.05)/lambda, gradient (1/(A lambda), -t95/lambda).
  const Eigen::Vector2d gradient(1.0 / (out.A * out.lambda), -t95 / out.lambda);
  const Eigen::Matrix2d cov = chosen.covariance.topLeftCorner<2, 2>();
  out.t95_stderr = std::sqrt(std::max(0.0, gradient.dot(cov * gradient)));
  return out;
}

}  // namespace bedmix::mixing
