"""Column and entry indices of the packed arrays of :class:`moorline.kernels.line.KernelLine`
(plain integers, shared by the Python packing and the compiled kernels)."""

# columns of ``seg`` (per segment)
L, EA, DIAM, CDN, CDT, CAN, CAT, DAMP = range(8)
# columns of ``node`` (per node, lumped half of each adjacent segment)
WEIGHT, AREA, MASS = range(3)
# entries of ``par``
(RHO, MUDLINE, HAS_SOIL, SU0, SU_K, NC, E_T, E_N, SLIP, BED_K, BED_C, HEAVIEST, DAMPED,
 HAS_CAT, HAS_CURRENT, NC_DYNAMIC) = range(16)
N_PAR = 16
