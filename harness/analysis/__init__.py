"""Analysis of the reduced dynamics: harmonic balance (Section 4), the feedforward amplitude
(Section 5), the exact limit cycle by Newton shooting through the FMU (Section 7) and its
pseudo-arclength continuation in A or Omega (:mod:`.continuation`)."""
