// sin and cos of 4 lanes, the AVX2 polynomial of the experiment on branch speed-sleef-experiment
// (commit 9dd602a, cpp/src/chain_trig_avx2.cpp): Cody-Waite reduction by pi/2, msun kernels, 1.63 ulp
// worst measured there; valid for |x| < 1e5 (the chain angles here are small).
#pragma once
// sin and cos of 4 lanes: Cody-Waite reduction by pi/2 in three FMA steps, msun's kernel polynomials.
inline void sincos4_poly(__m256d x, __m256d* s_out, __m256d* c_out) {
  const __m256d two_over_pi = _mm256_set1_pd(0.63661977236758134308);
  const __m256d q = _mm256_round_pd(_mm256_mul_pd(x, two_over_pi), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  // pi/2 = P1 + P2 + P3 (msun's pio2_1, pio2_2, pio2_3: 33 + 33 + 53 bits)
  __m256d r = _mm256_fnmadd_pd(q, _mm256_set1_pd(1.57079632673412561417e+00), x);
  r = _mm256_fnmadd_pd(q, _mm256_set1_pd(6.07710050630396597660e-11), r);
  r = _mm256_fnmadd_pd(q, _mm256_set1_pd(2.02226624871116645580e-21), r);
  const __m256d z = _mm256_mul_pd(r, r);
  // sin(r) = r + r z (S1 + z (S2 + ... + z S6))
  __m256d ps = _mm256_set1_pd(1.58969099521155010221e-10);
  ps = _mm256_fmadd_pd(ps, z, _mm256_set1_pd(-2.50507602534068634195e-08));
  ps = _mm256_fmadd_pd(ps, z, _mm256_set1_pd(2.75573137070700676789e-06));
  ps = _mm256_fmadd_pd(ps, z, _mm256_set1_pd(-1.98412698298579493134e-04));
  ps = _mm256_fmadd_pd(ps, z, _mm256_set1_pd(8.33333333332248946124e-03));
  ps = _mm256_fmadd_pd(ps, z, _mm256_set1_pd(-1.66666666666666324348e-01));
  const __m256d sr = _mm256_fmadd_pd(_mm256_mul_pd(r, z), ps, r);
  // cos(r) = 1 - z/2 + z^2 (C1 + z (C2 + ... + z C6))
  __m256d pc = _mm256_set1_pd(-1.13596475577881948265e-11);
  pc = _mm256_fmadd_pd(pc, z, _mm256_set1_pd(2.08757232129817482790e-09));
  pc = _mm256_fmadd_pd(pc, z, _mm256_set1_pd(-2.75573143513906633035e-07));
  pc = _mm256_fmadd_pd(pc, z, _mm256_set1_pd(2.48015872894767294178e-05));
  pc = _mm256_fmadd_pd(pc, z, _mm256_set1_pd(-1.38888888888741095749e-03));
  pc = _mm256_fmadd_pd(pc, z, _mm256_set1_pd(4.16666666666666019037e-02));
  const __m256d hz = _mm256_mul_pd(z, _mm256_set1_pd(0.5));
  const __m256d w = _mm256_sub_pd(_mm256_set1_pd(1.0), hz);
  // msun: w + (((1 - w) - hz) + z^2 pc): the rounding of 1 - hz recovered
  const __m256d corr = _mm256_sub_pd(_mm256_sub_pd(_mm256_set1_pd(1.0), w), hz);
  const __m256d cr = _mm256_add_pd(w, _mm256_fmadd_pd(_mm256_mul_pd(z, z), pc, corr));
  // quadrant n = q mod 4: n=0 (s, c) = (sr, cr); 1: (cr, -sr); 2: (-sr, -cr); 3: (-cr, sr)
  const __m256i n = _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(q));
  const __m256i one = _mm256_set1_epi64x(1), two = _mm256_set1_epi64x(2);
  const __m256d swap = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(n, one), one));
  __m256d s = _mm256_blendv_pd(sr, cr, swap), c = _mm256_blendv_pd(cr, sr, swap);
  const __m256d sign_bit = _mm256_set1_pd(-0.0);
  const __m256d neg_s = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(n, two), two));
  const __m256d neg_c = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(_mm256_add_epi64(n, one), two), two));
  s = _mm256_xor_pd(s, _mm256_and_pd(neg_s, sign_bit));
  c = _mm256_xor_pd(c, _mm256_and_pd(neg_c, sign_bit));
  *s_out = s; *c_out = c;
}
