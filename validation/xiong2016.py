"""The numbers of Xiong, Yang & Zhao (2016), Ocean Engineering 121, 403-413, that moorline is
checked against (docs/reference.md, "Validation targets"). Forces in kN, lengths in m, as
printed in the paper; the paper's frame moved to moorline's (z = 0 at still water)."""

#: Table 1: (T*, theta0 [deg]) of the six embedded-chain cases; 20 elements in the paper.
TABLE1_CASES = ((2, 1), (2, 10), (2, 30), (20, 1), (20, 10), (20, 30))
TABLE1_ELEMENTS = 20

#: Table 3, no soil, padeye on the seabed, fairlead 310 m above it: fairlead x [m] ->
#: (Fx, Fz, total) [kN] of the paper's solver ("present") and of OrcaFlex.
TABLE3 = {
    190.0: {"present": (252.1, 661.8, 708.2), "OrcaFlex": (251.2, 659.9, 706.1)},
    200.0: {"present": (885.2, 1602.3, 1830.6), "OrcaFlex": (885.7, 1603.7, 1832.0)},
    210.0: {"present": (4831.5, 7354.7, 8799.7), "OrcaFlex": (4824.1, 7346.2, 8788.5)},
}

#: Table 4, fairlead at (200, 0, 0): case -> (fairlead Fx, Fz, total, TDP Fx, Fz, total) [kN].
TABLE4 = {
    "A": (850.2, 1544.9, 1763.4, 852.1, 1034.4, 1340.2),
    "B": (228.8, 598.2, 640.4, 228.8, 41.4, 232.5),
    "C": (850.4, 1545.2, 1763.8, 850.4, 1033.3, 1338.2),
    "D": (872.1, 1584.9, 1809.0, 872.1, 1028.1, 1348.2),
}
TABLE4_COLUMNS = ("fairlead Fx", "fairlead Fz", "fairlead total", "TDP Fx", "TDP Fz",
                  "TDP total")

#: Section 5.2, a = 12 m, T = 100 s (Fig. 14): peak fairlead tension [kN] and Case A's TDP
#: amplitude [m].
SLOW_SURGE = (12.0, 100.0)
SLOW_PEAK = {"A": 10262.8, "C": 10386.7, "D": 10238.9}
SLOW_TDP_AMPLITUDE = 5.65

#: Section 5.2, a = 6 m, T = 10 s (Fig. 15): Case A's peak fairlead tension [kN], the other
#: cases relative to A [%], and Case A's TDP x range [m].
WAVE_SURGE = (6.0, 10.0)
WAVE_PEAK_A = 5604.3
WAVE_RELATIVE = {  # (load, statistic) -> (C vs A, D vs A) [%]
    ("fairlead_tension", "max"): (4.4, 2.8),
    ("fairlead_tension", "mean"): (-4.6, -3.9),
    ("anchor_tension", "max"): (5.4, 3.0),
    ("anchor_tension", "mean"): (-3.1, -3.7),
}
WAVE_TDP_RANGE = (6.7, 15.4)
