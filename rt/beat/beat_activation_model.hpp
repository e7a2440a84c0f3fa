#pragma once
// The bar pointer's observations from the beat network's activations (rt/beat/beat_network.hpp), as
// madmom's dynamic Bayesian networks take a neural network's (Böck, Krebs & Widmer, ISMIR 2016): the
// first 1/cells of every beat is its beat region, heard with the probability the network gives a
// downbeat (the bar's first beat) or a beat (the others); the rest of the beat with the probability of
// no beat, shared over its cells-1 cells. The same state space, Viterbi and forward filter as the
// rhythm model's observations use, through a structure-only RhythmModel: two kinds (0 = a bar's first
// beat, 1 = any other), `cells` cells a beat, and the meters to consider.
#include <vector>

#include "rhythm_model.hpp"

namespace d2m {

inline constexpr int kActivationCells = 16;  // madmom's observation lambda

// The structure: beats per bar for each meter (e.g. {3, 4}). Its Gaussians are never evaluated.
RhythmModel beat_activation_structure(const std::vector<int>& meters = {3, 4}, int cells = kActivationCells);
// That structure for the meters d2m tracks (3 and 4), made once.
const RhythmModel& builtin_activation_structure();

// One frame's (no beat, beat, downbeat) probabilities as log-likelihoods of the structure's classes
// (2 x cells of them). Allocates nothing.
void activation_log_likelihoods(const float* p, int cells, float* out);

}  // namespace d2m
