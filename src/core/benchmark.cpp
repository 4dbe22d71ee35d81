#include "unstuck/benchmark.hpp"

#include <algorithm>
#include <map>

#include "unstuck/random.hpp"

namespace unstuck {

namespace {

// Seed slots of derive_seed() of the benchmark's own streams, kept apart from the conditions'
// slots (small integers): "ARENA" + the family, and "BOOT".
constexpr std::uint64_t kArenaSlot = 0x4152454E41000000ull;
constexpr std::uint64_t kBootstrapSlot = 0x424F4F5400000000ull;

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
  std::vector<SurvivalObservation> sample;
  double found_steps = 0.0, eaten = 0.0;
  for (const TrialResult& t : result.runs) {
    sample.push_back({static_cast<double>(t.steps), t.found_all});
    eaten += t.patches_eaten;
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
  return s;
}

}  // namespace unstuck
