#include "learning/mixture.h"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/angles.h"
#include "core/rng.h"
#include "learning/circular.h"

namespace graspcue::learning {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;
constexpr double kLogitBound = 50.0;

// The data as unit vectors: cos(theta - mu) = c cos mu + s sin mu, so no cos() per evaluation.
struct Data {
  std::vector<double> c, s;
  int n() const { return static_cast<int>(c.size()); }
};

Data make_data_rad(const std::vector<double>& rad) {
  Data d;
  d.c.resize(rad.size());
  d.s.resize(rad.size());
  for (size_t i = 0; i < rad.size(); ++i) {
    d.c[i] = std::cos(rad[i]);
    d.s[i] = std::sin(rad[i]);
  }
  return d;
}

Data make_data_deg(const std::vector<double>& deg) {
  std::vector<double> rad(deg.size());
  for (size_t i = 0; i < deg.size(); ++i) rad[i] = deg_to_rad(wrap_deg(deg[i]));
  return make_data_rad(rad);
}

// Components in natural units.
struct Params {
  std::vector<double> mu, kappa, logp;
  int k() const { return static_cast<int>(mu.size()); }
};

// Per-evaluation scratch shared by the likelihood, posteriors and gradient.
struct Evaluation {
  double loglik = 0;
  double sum_log_tmax = 0;           // sum_i log t_{i, z_i} (the ICL entropy term)
  std::vector<double> nk;            // sum_i t_ik
  std::vector<double> sum_sin;       // sum_i t_ik sin(theta_i - mu_k)
  std::vector<double> sum_cos;       // sum_i t_ik cos(theta_i - mu_k)
  std::vector<double> sum_c, sum_s;  // sum_i t_ik (cos theta_i, sin theta_i) for the M-step
  std::vector<int> map_count;        // MAP assignment counts
};

void evaluate(const Data& d, const Params& p, Evaluation* ev) {
  const int k = p.k();
  std::vector<double> cm(k), sm(k), base(k), l(k);
  for (int j = 0; j < k; ++j) {
    cm[j] = std::cos(p.mu[j]);
    sm[j] = std::sin(p.mu[j]);
    base[j] = p.logp[j] - kLog2Pi - std::log(bessel_i0e(p.kappa[j])) - p.kappa[j];
  }
  ev->loglik = 0;
  ev->sum_log_tmax = 0;
  ev->nk.assign(k, 0.0);
  ev->sum_sin.assign(k, 0.0);
  ev->sum_cos.assign(k, 0.0);
  ev->sum_c.assign(k, 0.0);
  ev->sum_s.assign(k, 0.0);
  ev->map_count.assign(k, 0);
  double block = 1.0, log_totals = 0.0;
  int in_block = 0;
  for (int i = 0; i < d.n(); ++i) {
    const double ci = d.c[i], si = d.s[i];
    double lmax = -std::numeric_limits<double>::infinity();
    int jmax = 0;
    for (int j = 0; j < k; ++j) {
      l[j] = base[j] + p.kappa[j] * (ci * cm[j] + si * sm[j]);
      if (l[j] > lmax) {
        lmax = l[j];
        jmax = j;
      }
    }
    double total = 0;
    for (int j = 0; j < k; ++j) {
      l[j] = std::exp(l[j] - lmax);
      total += l[j];
    }
    // log(total) summed as the log of blocks of products: total is in [1, K], so 64 of them stay
    // far below overflow, and one log per block instead of per point saves a fifth of the time.
    ev->loglik += lmax;
    block *= total;
    if (++in_block == 64) {
      log_totals += std::log(block);
      block = 1.0;
      in_block = 0;
    }
    ev->map_count[jmax] += 1;
    const double inv = 1.0 / total;
    for (int j = 0; j < k; ++j) {
      const double t = l[j] * inv;
      ev->nk[j] += t;
      ev->sum_c[j] += t * ci;
      ev->sum_s[j] += t * si;
    }
  }
  log_totals += std::log(block);
  ev->loglik += log_totals;
  ev->sum_log_tmax = -log_totals;  // log t_{i,z_i} = (lmax - lmax) - log(total_i)
  for (int j = 0; j < k; ++j) {
    // sum t (cos(theta - mu)) = C cos mu + S sin mu; sum t sin(theta - mu) = S cos mu - C sin mu.
    ev->sum_cos[j] = ev->sum_c[j] * cm[j] + ev->sum_s[j] * sm[j];
    ev->sum_sin[j] = ev->sum_s[j] * cm[j] - ev->sum_c[j] * sm[j];
  }
}

// x = [mu, eta, a_1..a_{K-1}] -> Params.
Params unpack(int k, const double* x) {
  Params p;
  p.mu.assign(x, x + k);
  p.kappa.resize(k);
  for (int j = 0; j < k; ++j) p.kappa[j] = std::exp(x[k + j]);
  p.logp.resize(k);
  double amax = 0;  // a_K = 0
  for (int j = 0; j + 1 < k; ++j) amax = std::max(amax, x[2 * k + j]);
  double z = std::exp(0 - amax);
  for (int j = 0; j + 1 < k; ++j) z += std::exp(x[2 * k + j] - amax);
  const double logz = amax + std::log(z);
  for (int j = 0; j + 1 < k; ++j) p.logp[j] = x[2 * k + j] - logz;
  p.logp[k - 1] = -logz;
  return p;
}

std::vector<double> pack(const Params& p) {
  const int k = p.k();
  std::vector<double> x(3 * k - 1);
  for (int j = 0; j < k; ++j) {
    x[j] = p.mu[j];
    x[k + j] = std::log(std::max(p.kappa[j], kKappaFloor));
  }
  for (int j = 0; j + 1 < k; ++j) {
    x[2 * k + j] = std::clamp(p.logp[j] - p.logp[k - 1], -kLogitBound, kLogitBound);
  }
  return x;
}

double loglik_and_grad(const Data& d, int k, const double* x, double* grad) {
  const Params p = unpack(k, x);
  Evaluation ev;
  evaluate(d, p, &ev);
  if (grad != nullptr) {
    const double n = d.n();
    for (int j = 0; j < k; ++j) {
      grad[j] = p.kappa[j] * ev.sum_sin[j];
      grad[k + j] = p.kappa[j] * (ev.sum_cos[j] - mean_resultant_length(p.kappa[j]) * ev.nk[j]);
    }
    for (int j = 0; j + 1 < k; ++j) grad[2 * k + j] = ev.nk[j] - n * std::exp(p.logp[j]);
  }
  return ev.loglik;
}

struct NloptContext {
  const Data* data;
  int k;
  int evaluations = 0;
};

double nlopt_objective(unsigned n, const double* x, double* grad, void* raw) {
  auto* ctx = static_cast<NloptContext*>(raw);
  (void)n;
  ctx->evaluations++;
  const double v = loglik_and_grad(*ctx->data, ctx->k, x, grad);
  if (!std::isfinite(v)) {
    if (grad != nullptr) std::fill(grad, grad + 3 * ctx->k - 1, 0.0);
    return -1e300;
  }
  return v;
}

// EM from an initial parameter set; kappa clamped to [kKappaFloor, kappa_max].
Params run_em(const Data& d, Params p, const MixtureOptions& o) {
  const int k = p.k();
  Evaluation ev;
  double prev = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < o.em_iterations; ++it) {
    evaluate(d, p, &ev);
    if (ev.loglik - prev < 1e-7 * std::max(1.0, std::fabs(ev.loglik))) break;
    prev = ev.loglik;
    for (int j = 0; j < k; ++j) {
      const double nk = ev.nk[j];
      if (nk <= 1e-12) {
        p.logp[j] = std::log(1e-300);
        continue;
      }
      p.logp[j] = std::log(nk / d.n());
      p.mu[j] = std::atan2(ev.sum_s[j], ev.sum_c[j]);
      const double r = std::hypot(ev.sum_c[j], ev.sum_s[j]) / nk;
      p.kappa[j] = std::clamp(inverse_mean_resultant_length(std::min(r, 1.0), o.kappa_max),
                              kKappaFloor, o.kappa_max);
    }
  }
  return p;
}

Params polish_lbfgs(const Data& d, const Params& start, const MixtureOptions& o) {
  const int k = start.k();
  const unsigned dim = 3 * k - 1;
  std::vector<double> x = pack(start);
  std::vector<double> lb(dim), ub(dim);
  for (int j = 0; j < k; ++j) {
    lb[j] = -HUGE_VAL;
    ub[j] = HUGE_VAL;
    lb[k + j] = std::log(kKappaFloor);
    ub[k + j] = std::log(o.kappa_max);
    x[k + j] = std::clamp(x[k + j], lb[k + j], ub[k + j]);
  }
  for (int j = 0; j + 1 < k; ++j) {
    lb[2 * k + j] = -kLogitBound;
    ub[2 * k + j] = kLogitBound;
  }
  nlopt_opt opt = nlopt_create(NLOPT_LD_LBFGS, dim);
  if (opt == nullptr) return start;
  NloptContext ctx{&d, k};
  nlopt_set_max_objective(opt, nlopt_objective, &ctx);
  nlopt_set_lower_bounds(opt, lb.data());
  nlopt_set_upper_bounds(opt, ub.data());
  nlopt_set_ftol_rel(opt, 1e-9);
  nlopt_set_xtol_rel(opt, 1e-7);
  nlopt_set_maxeval(opt, 200);
  double best = -HUGE_VAL;
  const nlopt_result rc = nlopt_optimize(opt, x.data(), &best);
  nlopt_destroy(opt);
  // On failure (rc < 0 other than roundoff) x still holds the best point NLopt saw, but keep the
  // EM start unless the polish actually improved it.
  if (rc < 0 && rc != NLOPT_ROUNDOFF_LIMITED) return start;
  Params p = unpack(k, x.data());
  for (int j = 0; j < k; ++j) p.kappa[j] = std::clamp(p.kappa[j], kKappaFloor, o.kappa_max);
  return p;
}

// k-means++ on the circle with distance 1 - cos; returns false when fewer than k distinct centres
// exist (all points equal, ...).
bool seed_centres(const Data& d, int k, Rng& rng, std::vector<int>* centres) {
  const int n = d.n();
  centres->clear();
  centres->push_back(static_cast<int>(rng.below(n)));
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  while (static_cast<int>(centres->size()) < k) {
    const int last = centres->back();
    double total = 0;
    for (int i = 0; i < n; ++i) {
      const double di = 1.0 - (d.c[i] * d.c[last] + d.s[i] * d.s[last]);
      dist[i] = std::min(dist[i], std::max(0.0, di));
      total += dist[i];
    }
    if (total <= 1e-15) return false;
    double u = rng.uniform() * total;
    int pick = n - 1;
    for (int i = 0; i < n; ++i) {
      u -= dist[i];
      if (u < 0 && dist[i] > 0) {
        pick = i;
        break;
      }
    }
    if (dist[pick] <= 0) return false;
    centres->push_back(pick);
  }
  return true;
}

// Hard assignment to the nearest centre, then per-cluster moments.
Params init_from_centres(const Data& d, const std::vector<int>& centres, const MixtureOptions& o) {
  const int k = static_cast<int>(centres.size());
  std::vector<double> sc(k, 0), ss(k, 0), cnt(k, 0);
  for (int i = 0; i < d.n(); ++i) {
    int best = 0;
    double best_dot = -2;
    for (int j = 0; j < k; ++j) {
      const double dot = d.c[i] * d.c[centres[j]] + d.s[i] * d.s[centres[j]];
      if (dot > best_dot) {
        best_dot = dot;
        best = j;
      }
    }
    sc[best] += d.c[i];
    ss[best] += d.s[i];
    cnt[best] += 1;
  }
  Params p;
  p.mu.resize(k);
  p.kappa.resize(k);
  p.logp.resize(k);
  for (int j = 0; j < k; ++j) {
    const double nk = std::max(cnt[j], 1.0);
    p.mu[j] = cnt[j] > 0 ? std::atan2(ss[j], sc[j]) : std::atan2(d.s[centres[j]], d.c[centres[j]]);
    const double r = cnt[j] > 0 ? std::hypot(sc[j], ss[j]) / nk : 0.5;
    p.kappa[j] = std::clamp(inverse_mean_resultant_length(std::min(r, 1.0), o.kappa_max),
                            std::max(kKappaFloor, 1.0), o.kappa_max);
    p.logp[j] = std::log(nk / d.n());
  }
  // Renormalise (empty clusters were counted as 1).
  double z = 0;
  for (double lp : p.logp) z += std::exp(lp);
  for (double& lp : p.logp) lp -= std::log(z);
  return p;
}

MixtureFit to_fit(const Data& d, const Params& p, const Evaluation& ev) {
  MixtureFit fit;
  fit.k = p.k();
  fit.n = d.n();
  fit.loglik = ev.loglik;
  fit.icl =
      ev.loglik + ev.sum_log_tmax - 0.5 * (3 * p.k() - 1) * std::log(static_cast<double>(d.n()));
  for (int j = 0; j < p.k(); ++j) {
    VonMisesComponent c;
    c.mu_deg = wrap_deg(rad_to_deg(p.mu[j]));
    c.kappa = p.kappa[j];
    c.p = std::exp(p.logp[j]);
    c.n_points = ev.map_count[j];
    fit.components.push_back(c);
  }
  std::sort(
      fit.components.begin(), fit.components.end(),
      [](const VonMisesComponent& a, const VonMisesComponent& b) { return a.mu_deg < b.mu_deg; });
  return fit;
}

MixtureFit fit_one(const Data& d, int k, const MixtureOptions& o) {
  const int n = d.n();
  MixtureFit none;
  none.n = n;
  if (n == 0 || k < 1) return none;
  if (k == 1) {
    // Closed form: the ML mean direction and the ML kappa (A(kappa) = R), capped.
    double sc = 0, ss = 0;
    for (int i = 0; i < n; ++i) {
      sc += d.c[i];
      ss += d.s[i];
    }
    Params p;
    p.mu = {std::atan2(ss, sc)};
    const double r = std::min(1.0, std::hypot(sc, ss) / n);
    p.kappa = {std::clamp(inverse_mean_resultant_length(r, o.kappa_max), kKappaFloor, o.kappa_max)};
    p.logp = {0.0};
    Evaluation ev;
    evaluate(d, p, &ev);
    return to_fit(d, p, ev);
  }
  if (n < k * o.min_points_per_component) return none;
  // Every restart runs the EM warm start (cheap, ~20 evaluations); only the best valid one is
  // polished by LBFGS (~40 evaluations). Polishing every start cost ~3x as much and, in the
  // recovery tests, never found a better optimum.
  struct Start {
    Params p;
    double loglik;
    bool valid;
  };
  std::vector<Start> starts;
  std::vector<int> centres;
  for (int r = 0; r < std::max(1, o.restarts); ++r) {
    Rng rng(o.seed, static_cast<uint64_t>(k), Purpose::kMixtureInit, static_cast<uint64_t>(r));
    if (!seed_centres(d, k, rng, &centres)) continue;
    Params p = run_em(d, init_from_centres(d, centres, o), o);
    Evaluation ev;
    evaluate(d, p, &ev);
    bool ok = std::isfinite(ev.loglik);
    for (int j = 0; j < k && ok; ++j) ok = ev.map_count[j] >= o.min_points_per_component;
    starts.push_back({std::move(p), ev.loglik, ok});
  }
  auto valid = [&](const Evaluation& ev) {
    if (!std::isfinite(ev.loglik)) return false;
    for (int j = 0; j < k; ++j) {
      if (ev.map_count[j] < o.min_points_per_component) return false;
    }
    return true;
  };
  // The best valid EM solution is polished by LBFGS; if the polish leaves a component with too few
  // points (or does not improve), the EM solution stands.
  int pick = -1;
  for (size_t i = 0; i < starts.size(); ++i) {
    if (!starts[i].valid) continue;
    if (pick < 0 || starts[i].loglik > starts[pick].loglik) pick = static_cast<int>(i);
  }
  if (pick < 0) return none;
  Params best = starts[pick].p;
  Evaluation best_ev;
  evaluate(d, best, &best_ev);
  Params q = polish_lbfgs(d, best, o);
  Evaluation ev;
  evaluate(d, q, &ev);
  if (ev.loglik > best_ev.loglik && valid(ev)) {
    best = std::move(q);
    best_ev = ev;
  }
  return to_fit(d, best, best_ev);
}

void check_options(const MixtureOptions& o) {
  if (o.kmax < 1 || o.kmax > 50) throw std::invalid_argument("fit_mixture: kmax out of range");
  if (!(o.kappa_max > kKappaFloor)) throw std::invalid_argument("fit_mixture: bad kappa_max");
}

}  // namespace

MixtureFit fit_mixture_fixed_k(const std::vector<double>& angles_deg, int k,
                               const MixtureOptions& options) {
  check_options(options);
  return fit_one(make_data_deg(angles_deg), k, options);
}

MixtureFit fit_mixture(const std::vector<double>& angles_deg, const MixtureOptions& options) {
  check_options(options);
  const Data d = make_data_deg(angles_deg);
  MixtureFit best;
  best.n = d.n();
  if (d.n() == 0) return best;
  std::vector<MixtureCandidate> candidates;
  int worse_in_a_row = 0;
  for (int k = 1; k <= options.kmax; ++k) {
    if (k > 1 && d.n() < k * options.min_points_per_component) break;
    MixtureFit f = fit_one(d, k, options);
    if (f.k == 0) continue;
    candidates.push_back({f.k, f.loglik, f.icl});
    if (best.k == 0 || f.icl > best.icl) {
      best = std::move(f);
      worse_in_a_row = 0;
    } else if (options.stop_after_worse > 0 && ++worse_in_a_row >= options.stop_after_worse) {
      break;
    }
  }
  best.candidates = std::move(candidates);
  return best;
}

double mixture_loglik(const std::vector<double>& angles_deg,
                      const std::vector<VonMisesComponent>& components) {
  const Data d = make_data_deg(angles_deg);
  Params p;
  for (const auto& c : components) {
    p.mu.push_back(deg_to_rad(c.mu_deg));
    p.kappa.push_back(c.kappa);
    p.logp.push_back(std::log(c.p));
  }
  if (p.k() == 0) return -std::numeric_limits<double>::infinity();
  Evaluation ev;
  evaluate(d, p, &ev);
  return ev.loglik;
}

std::vector<double> component_posteriors(double theta_rad,
                                         const std::vector<VonMisesComponent>& components) {
  std::vector<double> log_p(components.size());
  double top = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < components.size(); ++k) {
    log_p[k] =
        std::log(components[k].p) +
        von_mises_log_density(theta_rad, deg_to_rad(components[k].mu_deg), components[k].kappa);
    top = std::max(top, log_p[k]);
  }
  double total = 0;
  for (const double lp : log_p) total += std::exp(lp - top);
  for (double& lp : log_p) lp = std::exp(lp - top) / total;
  return log_p;
}

double mixture_loglik_params(const std::vector<double>& angles_rad, int k, const double* x,
                             double* grad) {
  if (k < 1) throw std::invalid_argument("mixture_loglik_params: k < 1");
  return loglik_and_grad(make_data_rad(angles_rad), k, x, grad);
}

}  // namespace graspcue::learning
