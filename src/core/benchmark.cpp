#include "unstuck/benchmark.hpp"

#include <algorithm>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "unstuck/random.hpp"

namespace unstuck {

namespace {

// Seed slots of derive_seed() of the benchmark's own streams, kept apart from the conditions'
// slots (small integers): "ARENA" + the family, and "BOOT".
constexpr std::uint64_t kArenaSlot = 0x4152454E41000000ull;
constexpr std::uint64_t kBootstrapSlot = 0x424F4F5400000000ull;
constexpr std::uint64_t kSpeedBootstrapSlot = 0x5350454400000000ull;  // "SPED"

}  // namespace

std::uint64_t benchmark_arena_seed(std::uint64_t seed, ArenaFamily family, int index) {
  return derive_seed(seed, kArenaSlot + static_cast<std::uint64_t>(family),
                     static_cast<std::uint64_t>(index));
}

std::vector<BenchmarkArena> benchmark_arenas(std::uint64_t seed,
                                             const std::vector<ArenaFamily>& families,
                                             int per_family) {
  std::vector<BenchmarkArena> out;
  for (ArenaFamily f : families) {
    if (f == ArenaFamily::paper) {
      out.push_back({f, 0});
      continue;
    }
    for (int i = 0; i < per_family; ++i) out.push_back({f, benchmark_arena_seed(seed, f, i)});
  }
  return out;
}

BenchmarkRow benchmark_row(const BenchmarkArena& arena, const ConditionResult& result) {
  BenchmarkRow row;
  row.arena = arena;
  row.condition = result.condition;
  row.trials = static_cast<int>(result.runs.size());
  row.has_rungs = result.condition.def().strategy == Strategy::progress_recovery;
  std::vector<SurvivalObservation> sample;
  double found_steps = 0.0, eaten = 0.0;
  for (const TrialResult& t : result.runs) {
    sample.push_back({static_cast<double>(t.steps), t.found_all});
    eaten += t.patches_eaten;
    for (std::size_t i = 0; i < row.rungs.size(); ++i) row.rungs[i] += t.rungs[i];
    row.rung_failures += t.rung_failures;
    row.gave_up += t.gave_up;
    if (t.failure == Failure::numerical) ++row.numerical;
    if (t.found_all) {
      ++row.found_all;
      found_steps += static_cast<double>(t.steps);
    }
  }
  if (row.found_all > 0) row.mean_steps = found_steps / row.found_all;
  row.median_steps = kaplan_meier_median(sample);
  row.times = std::move(sample);
  row.patches_eaten_mean = row.trials > 0 ? eaten / row.trials : 0.0;
  return row;
}

namespace {

// Per arena, the conditions' ranks: 1 for the highest found-all rate, ties sharing midranks.
std::vector<double> best_first_ranks(const std::vector<BenchmarkRow>& arena_rows) {
  std::vector<double> negated;
  for (const BenchmarkRow& r : arena_rows) negated.push_back(-r.found_all_rate());
  return average_ranks(negated);
}

// The summary of the arenas `members` (indices into rows), with bootstrap draws from `rng`:
// each resample draws, family by family, as many of the family's arenas as it has.
std::vector<BenchmarkConditionSummary> summarize_arenas(
    const std::vector<std::vector<BenchmarkRow>>& rows, const std::vector<std::size_t>& members,
    Rng& rng) {
  const std::size_t k = rows.front().size();
  std::vector<BenchmarkConditionSummary> out(k);
  std::vector<std::vector<double>> ranks;
  for (std::size_t a : members) ranks.push_back(best_first_ranks(rows[a]));
  for (std::size_t c = 0; c < k; ++c) {
    out[c].condition = rows.front()[c].condition;
    out[c].arenas = static_cast<int>(members.size());
    double rate = 0.0, rank = 0.0;
    for (std::size_t i = 0; i < members.size(); ++i) {
      rate += rows[members[i]][c].found_all_rate();
      rank += ranks[i][c];
    }
    out[c].found_all_rate = rate / static_cast<double>(members.size());
    out[c].mean_rank = rank / static_cast<double>(members.size());
  }
  std::map<ArenaFamily, std::vector<std::size_t>> strata;
  for (std::size_t a : members) strata[rows[a].front().arena.family].push_back(a);
  std::vector<std::vector<double>> means(k);
  for (int b = 0; b < kBenchmarkBootstrapResamples; ++b) {
    std::vector<double> sum(k, 0.0);
    for (const auto& [family, arenas] : strata) {
      for (std::size_t draw = 0; draw < arenas.size(); ++draw) {
        const auto pick =
            static_cast<std::size_t>(rng.uniform01() * static_cast<double>(arenas.size()));
        for (std::size_t c = 0; c < k; ++c) sum[c] += rows[arenas[pick]][c].found_all_rate();
      }
    }
    for (std::size_t c = 0; c < k; ++c)
      means[c].push_back(sum[c] / static_cast<double>(members.size()));
  }
  for (std::size_t c = 0; c < k; ++c) {
    std::sort(means[c].begin(), means[c].end());
    out[c].interval = {quantile_sorted(means[c], 0.025), quantile_sorted(means[c], 0.975)};
  }
  return out;
}

// The speed of conditions i against j over every arena (see BenchmarkSpeedPair).
BenchmarkSpeedPair speed_pair(const std::vector<std::vector<BenchmarkRow>>& rows, std::size_t i,
                              std::size_t j, Rng& rng) {
  BenchmarkSpeedPair p;
  p.a = rows.front()[i].condition;
  p.b = rows.front()[j].condition;
  std::vector<std::vector<SurvivalObservation>> sa, sb;
  std::map<ArenaFamily, std::vector<double>> strata;  // the defined ratios, by family
  std::vector<double> ratios;
  for (const auto& arena_rows : rows) {
    const BenchmarkRow& ra = arena_rows[i];
    const BenchmarkRow& rb = arena_rows[j];
    sa.push_back(ra.times);
    sb.push_back(rb.times);
    if (ra.median_steps && rb.median_steps) {
      const double r = *ra.median_steps / *rb.median_steps;
      ratios.push_back(r);
      strata[ra.arena.family].push_back(r);
    }
  }
  p.log_rank = stratified_log_rank(sa, sb);
  p.arenas = static_cast<int>(ratios.size());
  if (ratios.empty()) return p;
  std::sort(ratios.begin(), ratios.end());
  p.ratio = quantile_sorted(ratios, 0.5);
  std::vector<double> medians, draw;
  for (int r = 0; r < kBenchmarkBootstrapResamples; ++r) {
    draw.clear();
    for (const auto& [family, values] : strata) {
      for (std::size_t d = 0; d < values.size(); ++d) {
        const auto pick =
            static_cast<std::size_t>(rng.uniform01() * static_cast<double>(values.size()));
        draw.push_back(values[pick]);
      }
    }
    std::sort(draw.begin(), draw.end());
    medians.push_back(quantile_sorted(draw, 0.5));
  }
  std::sort(medians.begin(), medians.end());
  p.interval = Interval{quantile_sorted(medians, 0.025), quantile_sorted(medians, 0.975)};
  return p;
}

}  // namespace

BenchmarkSummary summarize_benchmark(const std::vector<std::vector<BenchmarkRow>>& rows,
                                     std::uint64_t seed) {
  BenchmarkSummary s;
  s.bootstrap_seed = derive_seed(seed, kBootstrapSlot, 0);
  if (rows.empty() || rows.front().empty()) return s;
  Rng rng(s.bootstrap_seed);
  std::vector<std::size_t> all(rows.size());
  for (std::size_t a = 0; a < rows.size(); ++a) all[a] = a;
  s.overall = summarize_arenas(rows, all, rng);
  std::vector<ArenaFamily> order;
  for (const auto& r : rows) {
    if (std::find(order.begin(), order.end(), r.front().arena.family) == order.end())
      order.push_back(r.front().arena.family);
  }
  for (ArenaFamily f : order) {
    std::vector<std::size_t> members;
    for (std::size_t a = 0; a < rows.size(); ++a) {
      if (rows[a].front().arena.family == f) members.push_back(a);
    }
    s.families.push_back({f, summarize_arenas(rows, members, rng)});
  }
  // Friedman and Wilcoxon on the found-all rates, negated so that rank 1 is the best.
  std::vector<std::vector<double>> blocks;
  for (const auto& arena_rows : rows) {
    std::vector<double> block;
    for (const BenchmarkRow& r : arena_rows) block.push_back(-r.found_all_rate());
    blocks.push_back(block);
  }
  s.friedman = friedman_test(blocks);
  const std::size_t k = rows.front().size();
  // The signed-rank test ranks differences, which must tie when the rates' differences are
  // equal: 6/10 − 4/10 and 5/10 − 3/10 differ in the last bit as doubles. With every row of the
  // same trials (always, from the CLI) the counts found_all, whose differences are exact, give
  // the same test as the rates; otherwise the rates.
  bool same_trials = true;
  for (const auto& arena_rows : rows) {
    for (const BenchmarkRow& r : arena_rows)
      same_trials = same_trials && r.trials == rows[0][0].trials;
  }
  auto measure = [same_trials](const BenchmarkRow& r) {
    return same_trials ? static_cast<double>(r.found_all) : r.found_all_rate();
  };
  std::vector<double> raw;
  for (std::size_t i = 0; i < k; ++i) {
    for (std::size_t j = i + 1; j < k; ++j) {
      std::vector<double> x, y;
      for (const auto& arena_rows : rows) {
        x.push_back(measure(arena_rows[i]));
        y.push_back(measure(arena_rows[j]));
      }
      BenchmarkPairTest t{rows.front()[i].condition, rows.front()[j].condition,
                          wilcoxon_signed_rank(x, y), 1.0};
      raw.push_back(t.test.p);
      s.pairs.push_back(t);
    }
  }
  const std::vector<double> adjusted = holm_adjust(raw);
  for (std::size_t i = 0; i < s.pairs.size(); ++i) s.pairs[i].p_holm = adjusted[i];
  // Speed: the pairs' median ratios and stratified log-rank tests.
  s.speed_bootstrap_seed = derive_seed(seed, kSpeedBootstrapSlot, 0);
  Rng speed_rng(s.speed_bootstrap_seed);
  std::vector<double> log_rank_p;
  for (std::size_t i = 0; i < k; ++i) {
    for (std::size_t j = i + 1; j < k; ++j) {
      s.speed.push_back(speed_pair(rows, i, j, speed_rng));
      log_rank_p.push_back(s.speed.back().log_rank.p);
    }
  }
  const std::vector<double> speed_adjusted = holm_adjust(log_rank_p);
  for (std::size_t i = 0; i < s.speed.size(); ++i) s.speed[i].p_holm = speed_adjusted[i];
  return s;
}

std::vector<ExperimentResult> run_benchmark_arenas(const std::vector<BenchmarkRunArena>& arenas,
                                                   const ExperimentConfig& config, int threads,
                                                   const BenchmarkHooks& hooks) {
  std::atomic<bool> own_stop{false};
  std::atomic<bool>& stop = hooks.stop != nullptr ? *hooks.stop : own_stop;
  // The experiments: per arena, one per distinct model, its conditions in the config's order.
  struct Unit {
    std::size_t arena = 0;
    const ForagerModel* model = nullptr;
    std::vector<std::size_t> conditions;  ///< indices into config.conditions
  };
  std::vector<Unit> units;
  std::vector<std::vector<std::size_t>> units_of(arenas.size());
  for (std::size_t k = 0; k < arenas.size(); ++k) {
    for (std::size_t c = 0; c < config.conditions.size(); ++c) {
      const ForagerModel* m = &arenas[k].model_of(c);
      auto it = std::find_if(units_of[k].begin(), units_of[k].end(),
                             [&](std::size_t u) { return units[u].model == m; });
      if (it == units_of[k].end()) {
        units_of[k].push_back(units.size());
        units.push_back({k, m, {}});
        it = units_of[k].end() - 1;
      }
      units[*it].conditions.push_back(c);
    }
  }
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int wanted = threads > 0 ? threads : hardware;
  const int workers = std::max(1, std::min<int>(wanted, static_cast<int>(units.size())));
  std::vector<ExperimentResult> unit_results(units.size());
  std::vector<char> unit_ran(units.size(), 0);
  std::mutex mutex;  // every arena's on_trial, and `failure`
  std::exception_ptr failure;
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (;;) {
      const std::size_t u = next.fetch_add(1);
      if (u >= units.size() || stop.load()) return;
      const Unit& unit = units[u];
      ExperimentConfig each = config;
      each.threads = std::max(1, wanted / workers);
      each.conditions.clear();
      for (std::size_t c : unit.conditions) each.conditions.push_back(config.conditions[c]);
      ExperimentHooks h = hooks.arena ? hooks.arena(unit.arena) : ExperimentHooks{};
      // The experiment's condition i is the config's unit.conditions[i].
      if (h.known) {
        h.known = [&unit, known = std::move(h.known)](std::size_t ci, int t) {
          return known(unit.conditions[ci], t);
        };
      }
      if (h.on_trial) {
        h.on_trial = [&mutex, &unit, on_trial = std::move(h.on_trial)](std::size_t ci, int t,
                                                                       const TrialResult& r) {
          std::lock_guard<std::mutex> hold(mutex);
          on_trial(unit.conditions[ci], t, r);
        };
      }
      h.stop = &stop;
      try {
        unit_results[u] = run_experiment(*unit.model, each, h);
        unit_ran[u] = 1;
      } catch (...) {
        std::lock_guard<std::mutex> hold(mutex);
        if (!failure) failure = std::current_exception();
        stop.store(true);
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  // Each arena's result: its one experiment's, or its experiments' gathered.
  std::vector<ExperimentResult> results(arenas.size());
  for (std::size_t k = 0; k < arenas.size(); ++k) {
    if (units_of[k].size() == 1) {
      results[k] = std::move(unit_results[units_of[k].front()]);
      continue;
    }
    ExperimentResult& r = results[k];
    r.config = config;
    r.config.threads = std::max(1, wanted / workers);
    bool all_ran = true;
    for (std::size_t u : units_of[k]) all_ran = all_ran && unit_ran[u] != 0;
    if (!all_ran) {
      r.complete = false;  // an experiment of this arena never started: no conditions
      continue;
    }
    r.conditions.resize(config.conditions.size());
    for (std::size_t u : units_of[k]) {
      ExperimentResult& part = unit_results[u];
      for (std::size_t i = 0; i < units[u].conditions.size(); ++i)
        r.conditions[units[u].conditions[i]] = std::move(part.conditions[i]);
      r.total_steps += part.total_steps;
      r.simulated_steps += part.simulated_steps;
      r.wall_seconds = std::max(r.wall_seconds, part.wall_seconds);
      r.complete = r.complete && part.complete;
    }
  }
  return results;
}

bool benchmark_complete(const std::vector<ExperimentResult>& results) {
  bool complete = true;
  for (const ExperimentResult& r : results)
    complete = complete && r.complete && !r.conditions.empty();
  return complete;
}

BenchmarkOutcome benchmark_outcome(const std::vector<BenchmarkRunArena>& arenas,
                                   const std::vector<ExperimentResult>& results,
                                   const ExperimentConfig& config,
                                   const std::vector<ArenaFamily>& families, int arenas_per_family,
                                   double wall_seconds) {
  BenchmarkOutcome b;
  b.seed = config.seed;
  b.families = families;
  b.arenas_per_family = arenas_per_family;
  b.trials = config.trials;
  b.max_steps = config.max_steps;
  b.conditions = config.conditions;
  b.starts = config.starts;
  b.wall_seconds = wall_seconds;
  for (std::size_t k = 0; k < arenas.size(); ++k) {
    b.arenas.push_back(arenas[k].arena);
    b.arena_files.push_back(arenas[k].file);
    b.scenario_hashes.push_back(arenas[k].scenario_hash);
    std::vector<BenchmarkRow> rows;
    for (const ConditionResult& cr : results[k].conditions)
      rows.push_back(benchmark_row(arenas[k].arena, cr));
    b.rows.push_back(std::move(rows));
    b.total_steps += results[k].total_steps;
  }
  b.summary = summarize_benchmark(b.rows, b.seed);
  return b;
}

}  // namespace unstuck
