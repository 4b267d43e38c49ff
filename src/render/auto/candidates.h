// The automatic plan's check of what it would pick: every candidate it considers (the many-light
// settings its analysis of the scene chose, point lights with compensation where those are biased, the
// path tracer), each with the error its pilot predicts for one render of the full image, bias included,
// and the time that render would take. The plan then picks the least predicted error in the budget.
//
// Variance: from independent pilot renders of the candidate (four of a many-light candidate, pilot.h;
// their sample variance, each pixel relative to a scale that their own spikes do not lift:
// decide_plan.cpp's noiseScale). Bias: from the
// ratio of the candidate's pilot image mean to that of an unbiased estimate of the same pixels, per
// channel, less what the two images' own noise explains: compensated point lights of the same light
// sets, render by render, where those were measured (the noise the two share cancels), else the least
// noisy unbiased pilot (the path tracer's, or compensated VPLs'). Against the paired renders the bias is
// also measured pixel by pixel, so one that only moves light within the image (a blur) is seen; against
// the others only the mean is compared, and such a bias is not seen: what is predicted there is a lower
// bound of the bias, the part that loses or adds light.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "render/image.h"
#include "render/settings/render_settings.h"

namespace manylight {

struct CandidateEstimate {
  std::string name;         // the render options that make it ("--method vsl", "--method pt --spp 410")
  RenderSettings settings;  // what it would run
  bool unbiased = false;    // an estimator whose expectation is the image (the path tracer, compensated VPLs)
  double renderMs = 0;      // one render of the full image, GPU time as the pilot's passes predict it
  double varianceRelMse = 0;  // one render's noise, as its pilot renders show it
  double noiseAllowance = 1;  // what the prediction counts that noise as, over what its pilot shows
  std::array<double, 3> meanRatio{1, 1, 1};  // its image's mean over the unbiased estimate's, per channel
  std::array<double, 3> meanRatioError{0, 0, 0};  // the standard error of each ratio (both images' noise)
  std::string meanRatioOf;  // what the ratios are of: another candidate's name, or the path tracer's pilot; empty: itself
  double biasRelMse = 0;    // the relMSE the ratios explain beyond their standard errors (0 when unbiased)
};

// A many-light candidate's noise is counted at this multiple of what its pilot's renders show. Each is one
// draw of a light set, and a light set's noise is heavy tailed: a light that lands close to a surface
// seen in the image lights a few pixels tens of times too bright (compensation paths that reach it
// too), in perhaps one light set of five, so a few draws mostly miss the draws that rule the average.
// On the concert hall at 64x48 (4096 lights, compensated) the pilot's four renders read one render's
// relMSE as 0.037-0.039 on two seeds of three (0.116 on the third), where the average of 29 renders
// measured 0.087 a render and single renders 0.031-0.34 (six seeds, mean 0.096). The path tracer's
// pilot (32 samples a pixel, thousands of independent paths) needs none.
constexpr double kLightSetNoiseAllowance = 2;

// What the candidates are compared in: a time (ms: as many renders as fit), or, where targetRelMse > 0
// (--target-error), an error to reach (as many renders as it takes).
struct CandidateBudget {
  double ms = 0;
  double targetRelMse = 0;
  CandidateBudget(double ms = 0, double targetRelMse = 0) : ms(ms), targetRelMse(targetRelMse) {}
  bool toTarget() const { return targetRelMse > 0; }
};

// The error and time of a candidate run for a budget: as many renders as fit in its time, or as its noise
// needs to reach the target over what its bias leaves (kMaxRenders where its bias alone is the target or
// more), averaged; at least one, which may take longer than the time; one where a render has no noise.
constexpr uint32_t kMaxRenders = 65536;
uint32_t rendersInBudget(const CandidateEstimate& c, const CandidateBudget& budget);
// One render's noise as predicted: as its pilot shows it, times its allowance.
double predictedVariance(const CandidateEstimate& c);
double predictedRelMse(const CandidateEstimate& c, const CandidateBudget& budget);
double predictedMs(const CandidateEstimate& c, const CandidateBudget& budget);
// Its predicted error is at most the budget's target.
bool reachesTarget(const CandidateEstimate& c, const CandidateBudget& budget);

// The noise of one render from two independent renders a and b of it, guarded against rare samples
// (progressive.h): for renders of many samples a pixel (the path tracer's), where a firefly in one of two
// small renders is the heavy tail that rules a longer render's error, and measured against the mean it
// lifts it would hardly count. The guard overstates such renders' error (2-12x on the bundled scenes)
// rather than hide it. Not for renders of one sample a pixel, whose edge pixels differ by far more than
// 3x between any two renders.
double oneRenderRelMse(const Image& a, const Image& b);
// The same from two or more independent renders, each pixel's sample variance relative to an
// independent estimate of it (`scale`: another method's pilot image) rather than to the renders' mean: a
// spike in one of them then counts as the error it is instead of lifting the value it is measured
// against. What the plan predicts with.
double oneRenderRelMse(const std::vector<const Image*>& renders, const Image& scale);
Image meanImage(const Image& a, const Image& b);
// Per pixel and channel, the median of images of one size (of two: their mean).
Image medianImage(const std::vector<const Image*>& images);
// The standard error of the image mean of two independent renders, relative to it, summed over the
// channels: how far their mean can be trusted.
double relativeMeanError(const Image& a, const Image& b);

// Fills meanRatio, meanRatioError and biasRelMse of `c` from its two pilot images and the unbiased
// pilot's two (independent renders of the same pixels).
void estimateBias(CandidateEstimate& c, const Image& a, const Image& b, const Image& unbiasedA, const Image& unbiasedB);
// The same where the candidate's render a and the unbiased one's unbiasedA share their light set and pixel
// seeds (and b and unbiasedB theirs): each pair's noise is mostly the same (a light set's light swings an
// image mean by 20 % on the concert hall, the two estimators' ratio by 0.3 %), so the ratio of each
// pair's means sees a bias that the means of independent renders hide; its standard error is the two
// pairs' ratios' difference. The same pairing sees a bias that moves light within the image (the
// spheres' blur, light gathered on a glossy floor): per pixel, the two estimators' mean difference
// squared less its noise, relative to `scale` (as the variance is); the bias is the larger of the two.
void estimatePairedBias(CandidateEstimate& c, const Image& a, const Image& b, const Image& unbiasedA,
                        const Image& unbiasedB, const Image& scale);

// A default loses no light: a biased candidate is taken only where its pilot shows its image mean within
// kMeanBiasBound of the unbiased estimate's in every channel, by kMeanBiasStandardErrors of the ratio's
// standard error (as the pilot's two halves estimate it). A bias that the relMSE would accept (a darker image
// whose noise is lower) is then still left out: the plan's image mean is within the bound it states.
constexpr double kMeanBiasBound = 0.01;
constexpr double kMeanBiasStandardErrors = 2;
bool meanWithinBound(const CandidateEstimate& c);

// Of the candidates whose mean is within the bound (unbiased ones always are; of all where none is): the
// least predicted relMSE in the budget's time (the faster where they tie), or, to a target, the fastest
// to reach it (where none does, the least predicted relMSE).
size_t chooseCandidate(const std::vector<CandidateEstimate>& candidates, const CandidateBudget& budget);

// A table, one line a candidate: predicted relMSE, its bias share, the mean ratios, the time, and whether
// its mean was out of the bound.
std::string describeCandidates(const std::vector<CandidateEstimate>& candidates, const CandidateBudget& budget,
                               size_t chosen);

}  // namespace manylight
