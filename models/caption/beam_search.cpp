#include "models/caption/beam_search.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace clasp::caption {
namespace {

// Best score first; equal scores break on the token sequence so the output is deterministic.
bool better(const Hypothesis& a, const Hypothesis& b) {
  if (a.score != b.score) return a.score > b.score;
  return a.tokens < b.tokens;
}

// One extension of a live hypothesis, before its token sequence is built.
struct Candidate {
  double score, log_prob;
  uint32_t parent;  // index into the live hypotheses
  int token;
};

void check_rows(const models::MatF& lp, size_t prefixes) {
  CLASP_CHECK(lp.rows() == static_cast<Eigen::Index>(prefixes) && lp.cols() > 0,
              "beam search: step returned ", lp.rows(), "x", lp.cols(), " log-probs for ",
              prefixes, " prefixes");
}

// length^alpha, the divisor of a hypothesis' score; 1 for alpha = 0 (x / 1 is exactly x).
double length_divisor(int length, double length_penalty) {
  if (length_penalty == 0.0 || length <= 0) return 1.0;
  return std::pow(static_cast<double>(length), length_penalty);
}


// Every one-token extension of every live hypothesis, scored at its new length (score =
// log_prob / divisor), as light-weight (parent, token) entries.
void extensions(const std::vector<Hypothesis>& live, const models::MatF& lp, double divisor,
                std::vector<Candidate>& candidates) {
  candidates.clear();
  for (size_t b = 0; b < live.size(); ++b) {
    for (Eigen::Index v = 0; v < lp.cols(); ++v) {
      const double l = lp(static_cast<Eigen::Index>(b), v);
      CLASP_CHECK(!std::isnan(l) && l <= 1e-3, "beam search: step returned log-prob ", l,
                  " (NaN or positive) for token ", v);
      if (!std::isfinite(l)) continue;
      const double log_prob = live[b].log_prob + l;
      candidates.push_back({log_prob / divisor, log_prob,
                            static_cast<uint32_t>(b), static_cast<int>(v)});
    }
  }
}

// Sorts the first `width + live.size()` candidates into rank order and returns how many that is:
// only those can be taken (each live hypothesis has one end-token extension, so at most that many
// ranks pass before `width` live ones are found), and only they get token sequences.
size_t rank_extensions(const std::vector<Hypothesis>& live, size_t width,
                       std::vector<Candidate>& candidates) {
  // Best score first; ties on the token sequence, i.e. the parent's tokens, then the new token.
  const auto ranks_before = [&live](const Candidate& a, const Candidate& c) {
    if (a.score != c.score) return a.score > c.score;
    if (a.parent != c.parent) return live[a.parent].tokens < live[c.parent].tokens;
    return a.token < c.token;
  };
  const size_t keep = std::min(candidates.size(), width + live.size());
  std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(keep),
                    candidates.end(), ranks_before);
  return keep;
}

// The next beam from the top-`width` ranked candidates: finished ones retire to `finished`; live
// ones are kept until `width` live hypotheses exist (the next-ranked live candidates replace
// retired ones, so the beam stays full while there is anything to extend).
std::vector<Hypothesis> advance(const std::vector<Hypothesis>& live,
                                const std::vector<Candidate>& candidates, size_t keep,
                                size_t width, int len, int end_token,
                                std::vector<Hypothesis>& finished) {
  std::vector<Hypothesis> next;
  for (size_t r = 0; r < keep && next.size() < width; ++r) {
    const Candidate& c = candidates[r];
    const bool finished_now = c.token == end_token;
    if (finished_now && r >= width) continue;
    Hypothesis h;
    h.log_prob = c.log_prob;
    h.score = c.score;
    h.finished = finished_now;
    h.tokens.reserve(static_cast<size_t>(len));
    h.tokens = live[c.parent].tokens;
    h.tokens.push_back(c.token);
    (finished_now ? finished : next).push_back(std::move(h));
  }
  return next;
}
}  // namespace

double length_normalised(double log_prob, int length, double length_penalty) {
  return log_prob / length_divisor(length, length_penalty);
}

std::vector<Hypothesis> beam_search(const StepFn& step, const BeamOptions& o) {
  CLASP_CHECK(o.beam_width >= 1, "beam search: beam width must be >= 1, got ", o.beam_width);
  CLASP_CHECK(o.max_length >= 1, "beam search: max length must be >= 1, got ", o.max_length);
  CLASP_CHECK(o.n_best >= 0, "beam search: n_best must be >= 0, got ", o.n_best);
  CLASP_CHECK(std::isfinite(o.length_penalty) && o.length_penalty >= 0,
              "beam search: length penalty must be finite and >= 0");
  const size_t width = static_cast<size_t>(o.beam_width);
  const size_t n_best = o.n_best ? static_cast<size_t>(o.n_best) : width;

  std::vector<Hypothesis> live(1), finished;  // start: one empty hypothesis
  std::vector<std::vector<int>> prefixes;
  models::MatF lp;
  std::vector<Candidate> candidates;
  for (int len = 1; len <= o.max_length && !live.empty(); ++len) {
    prefixes.clear();
    for (const auto& h : live) prefixes.push_back(h.tokens);
    step(prefixes, lp);
    check_rows(lp, prefixes.size());
    if (o.end_token >= 0)
      CLASP_CHECK(o.end_token < lp.cols(), "beam search: end token ", o.end_token,
                  " outside a vocabulary of ", lp.cols());

    const double divisor = length_divisor(len, o.length_penalty);  // one pow per step, not per candidate
    extensions(live, lp, divisor, candidates);
    const size_t keep = rank_extensions(live, width, candidates);
    live = advance(live, candidates, keep, width, len, o.end_token, finished);

    // With alpha = 0 scores only fall as hypotheses grow, so once n_best finished ones beat the
    // best live hypothesis nothing can overtake them.
    if (o.length_penalty == 0.0 && finished.size() >= n_best && !live.empty()) {
      std::sort(finished.begin(), finished.end(), better);
      if (finished[n_best - 1].score >= live.front().score) live.clear();
    }
  }
  // Hypotheses cut at max_length compete with the finished ones.
  for (auto& h : live) finished.push_back(std::move(h));
  std::sort(finished.begin(), finished.end(), better);
  if (finished.size() > n_best) finished.resize(n_best);
  return finished;
}

Hypothesis greedy_decode(const StepFn& step, int max_length, int end_token) {
  CLASP_CHECK(max_length >= 1, "greedy decode: max length must be >= 1, got ", max_length);
  Hypothesis h;
  std::vector<std::vector<int>> prefixes(1);
  models::MatF lp;
  for (int len = 1; len <= max_length; ++len) {
    prefixes[0] = h.tokens;
    step(prefixes, lp);
    check_rows(lp, 1);
    CLASP_CHECK(!lp.array().isNaN().any(), "greedy decode: step returned NaN log-probs");
    Eigen::Index best = 0;
    lp.row(0).maxCoeff(&best);
    const double l = lp(0, best);
    CLASP_CHECK(std::isfinite(l), "greedy decode: every next token has probability 0");
    h.tokens.push_back(static_cast<int>(best));
    h.log_prob += l;
    if (static_cast<int>(best) == end_token) {
      h.finished = true;
      break;
    }
  }
  h.score = h.log_prob / static_cast<double>(h.tokens.size());
  return h;
}

}  // namespace clasp::caption
