# The paper's test case with the passive wave-filtering observer (Fossen & Strand 1999)
# in place of the low-pass filter, in SIL-ST: the estimator is set on the soft-PLC's
# regulator (GVL_PAR.iEstimator), which only the in-process targets allow.
extends: paper_beam_sea.yaml
name: paper_beam_sea_observer
description: >
  The paper's beam-sea case (wind 20 kn, current 1.5 kn, Hs 6.2 m, Tp 10.4 s, all from
  90° true) with estimator: observer.
target: softplc
plc: {estimator: observer}
