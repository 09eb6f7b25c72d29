"""scipy.signal.welch on the same 2^24-sample signal as spectral_bench (best of three)."""
import time

import numpy as np
import scipy.signal as ss

n, fs = 1 << 24, 1000.0
k = np.arange(n, dtype=np.uint64)
# The same 64-bit LCG as the Rust side, vectorised through its closed form would be
# long; generate it iteratively in chunks with Python ints is slow, so use numpy uint64
# arithmetic (wrapping multiply-add), identical bit for bit.
a, c = np.uint64(6364136223846793005), np.uint64(1442695040888963407)
s = np.empty(n, dtype=np.uint64)
state = np.uint64(12345)
with np.errstate(over="ignore"):
    # Jump-ahead in blocks: state_{i+1} = a state_i + c, done sequentially per block.
    block = 1 << 16
    mult = np.empty(block, dtype=np.uint64)
    add = np.empty(block, dtype=np.uint64)
    m, d = np.uint64(1), np.uint64(0)
    for i in range(block):
        m, d = m * a, d * a + c
        mult[i], add[i] = m, d
    for start in range(0, n, block):
        s[start:start + block] = mult * state + add
        state = s[start + block - 1]
e = (s >> np.uint64(11)).astype(np.float64) / float(1 << 53) - 0.5
t = np.arange(n) / fs
x = np.sin(2 * np.pi * 3.0 * t) + 0.3 * np.sin(2 * np.pi * 17.5 * t) + e
best = 1e9
for _ in range(3):
    t0 = time.perf_counter()
    f, p = ss.welch(x, fs=fs, nperseg=4096)
    best = min(best, time.perf_counter() - t0)
print(f"scipy_welch_2^24_nperseg4096 {best:.4f}  (checksum {p.sum():.6e})")
