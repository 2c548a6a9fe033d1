"""``informative-revealing``: Habibian et al.'s trade-off between asking what the robot needs
to learn and showing what it has learned (THRI 2022, eq. 15).

Over the candidate questions of ``revealing``, maximise
``IG(Q) + reveal_weight * b(Q)`` ("plain", eq. 15 as written) or
``IG(Q) + reveal_weight * log b(Q)`` ("log", not in the paper: a scale-stable variant). IG
is the mutual information of the ranking and w in bits, as the authors score it
(:func:`rankapp.learning.infogain.information_gain` / ln 2); b(Q) is a probability, so in
the plain form the revealing term matters only while b(Q) is not small.
"""

from __future__ import annotations

import math

import numpy as np

from rankapp.learning.infogain import information_gain, information_gain32
from rankapp.learning.samplers.revealing import RevealingSampler


class InformativeRevealingSampler(RevealingSampler):
    """IG (bits) plus ``reveal_weight`` times b(Q) or its log; weight 0 is IG alone, inf is
    ``revealing``."""

    def score(self, questions: np.ndarray, samples: np.ndarray,
              log_reveal: np.ndarray) -> np.ndarray:
        cfg = self.ctx.config
        if np.isinf(cfg.reveal_weight):
            return log_reveal
        # continuous questions are distinct random points: single precision ranks them as
        # double does (the same queries for 100 users, docs/learning.md, "Latency"); discrete
        # ones can tie to the last bit (the same rows in another order): double there
        gain = information_gain if self.ctx.discrete else information_gain32
        ig = gain(questions, samples, 1.0) / math.log(2.0)  # bits; samples are beta * w
        if cfg.reveal_weight == 0.0:
            return ig
        reveal = np.exp(log_reveal) if cfg.reveal_form == "plain" else log_reveal
        return ig + cfg.reveal_weight * reveal
