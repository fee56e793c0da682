// The bond passes with AVX2 and FMA, four bonds of a row at a time. Every function here
// carries the target attribute, so the rest of the program stays portable; the caller
// checks vectorised_available() first. The arithmetic is that of the portable passes in
// mps_elastic.cpp (see there for the formulas and their derivation), rearranged into fused
// multiply-adds.
//
// The particle data a bond needs from its far end j are packed 4 doubles per particle, so
// that four bonds load four records and transpose them (8 shuffles) instead of gathering
// each field. A row whose length is not a multiple of 4 ends with one masked step: the
// lanes past the row read the next row's bonds (valid indices, kPad entries of padding at
// the end) and are cleared before they are summed.

#include <immintrin.h>

#include "bond_kernel.h"

namespace embank::solver::kernel {

bool vectorised_available() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

namespace {

#define EMBANK_AVX2 __attribute__((target("avx2,fma"), always_inline)) inline

struct Quad {
  __m256d c0, c1, c2, c3;  ///< field k of the four records
};

/// Loads the 4-double records of particles j[0..3] and transposes them into fields.
EMBANK_AVX2 Quad load_records(const double* base, const std::int32_t* j) {
  const __m256d r0 = _mm256_loadu_pd(base + 4 * static_cast<std::int64_t>(j[0]));
  const __m256d r1 = _mm256_loadu_pd(base + 4 * static_cast<std::int64_t>(j[1]));
  const __m256d r2 = _mm256_loadu_pd(base + 4 * static_cast<std::int64_t>(j[2]));
  const __m256d r3 = _mm256_loadu_pd(base + 4 * static_cast<std::int64_t>(j[3]));
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  return {_mm256_permute2f128_pd(t0, t2, 0x20), _mm256_permute2f128_pd(t1, t3, 0x20),
          _mm256_permute2f128_pd(t0, t2, 0x31), _mm256_permute2f128_pd(t1, t3, 0x31)};
}

EMBANK_AVX2 double hsum(__m256d v) {
  const __m128d lo = _mm256_castpd256_pd128(v), hi = _mm256_extractf128_pd(v, 1);
  const __m128d s = _mm_add_pd(lo, hi);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

/// Lanes k < count set (count in 1..4).
EMBANK_AVX2 __m256d lane_mask(std::int64_t count) {
  const __m256i idx = _mm256_set_epi64x(3, 2, 1, 0);
  return _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(count), idx));
}

/// Minimum-image x difference: dx - L where dx > L/2, dx + L where dx < -L/2.
EMBANK_AVX2 __m256d wrap(__m256d dx, __m256d period, __m256d half) {
  const __m256d neg_half = _mm256_sub_pd(_mm256_setzero_pd(), half);
  const __m256d above = _mm256_and_pd(_mm256_cmp_pd(dx, half, _CMP_GT_OQ), period);
  const __m256d below = _mm256_and_pd(_mm256_cmp_pd(dx, neg_half, _CMP_LT_OQ), period);
  return _mm256_add_pd(_mm256_sub_pd(dx, above), below);
}

/// The kinematics of four bonds of particle i: r, u = r - R(theta_ij) r0, R r0.
struct Kin {
  __m256d rx, ry, ux, uy, rr0x, rr0y;
};

struct Centre {
  __m256d x, y, c, s;
};

template <bool kPeriodic>
EMBANK_AVX2 Kin kinematics(const Args& a, const Centre& ci, const Quad& rj, std::int64_t q, __m256d period,
                           __m256d half) {
  Kin k;
  k.rx = _mm256_sub_pd(rj.c0, ci.x);
  if constexpr (kPeriodic) k.rx = wrap(k.rx, period, half);
  k.ry = _mm256_sub_pd(rj.c1, ci.y);
  const __m256d c = _mm256_fmsub_pd(ci.c, rj.c2, _mm256_mul_pd(ci.s, rj.c3));
  const __m256d s = _mm256_fmadd_pd(ci.s, rj.c2, _mm256_mul_pd(ci.c, rj.c3));
  const __m256d r0x = _mm256_loadu_pd(a.r0x + q), r0y = _mm256_loadu_pd(a.r0y + q);
  k.rr0x = _mm256_fmsub_pd(c, r0x, _mm256_mul_pd(s, r0y));
  k.rr0y = _mm256_fmadd_pd(s, r0x, _mm256_mul_pd(c, r0y));
  k.ux = _mm256_sub_pd(k.rx, k.rr0x);
  k.uy = _mm256_sub_pd(k.ry, k.rr0y);
  return k;
}

EMBANK_AVX2 Centre centre(const Args& a, std::int64_t i) {
  const double* p = a.state + 4 * i;
  return {_mm256_set1_pd(p[0]), _mm256_set1_pd(p[1]), _mm256_set1_pd(p[2]), _mm256_set1_pd(p[3])};
}

template <bool kPeriodic, bool kDamped, bool kPlastic>
__attribute__((target("avx2,fma"))) void pass1(const Args& a, std::int64_t begin, std::int64_t end) {
  const __m256d period = _mm256_set1_pd(a.period), half = _mm256_set1_pd(0.5 * a.period);
  const __m256d one = _mm256_set1_pd(1.0), halfv = _mm256_set1_pd(0.5);
  for (std::int64_t i = begin; i < end; ++i) {
    const Centre ci = centre(a, i);
    __m256d vix = _mm256_setzero_pd(), viy = vix, omi = vix;
    if constexpr (kDamped) {
      vix = _mm256_set1_pd(a.rates[4 * i]);
      viy = _mm256_set1_pd(a.rates[4 * i + 1]);
      omi = _mm256_set1_pd(a.rates[4 * i + 2]);
    }
    __m256d th = _mm256_setzero_pd(), thd = th, axx = th, axy = th, ayx = th, ayy = th, dev = th;
    const std::int64_t q_end = a.offset[i + 1];
    for (std::int64_t q = a.offset[i]; q < q_end; q += 4) {
      const std::int64_t left = q_end - q;
      const bool full = left >= 4;
      const __m256d mask = full ? _mm256_castsi256_pd(_mm256_set1_epi64x(-1)) : lane_mask(left);
      const Quad rj = load_records(a.state, a.j + q);
      const Kin k = kinematics<kPeriodic>(a, ci, rj, q, period, half);
      __m256d inv = _mm256_div_pd(one, _mm256_sqrt_pd(_mm256_fmadd_pd(k.rx, k.rx, _mm256_mul_pd(k.ry, k.ry))));
      if (full) {
        _mm256_storeu_pd(a.inv + q, inv);
      } else {
        _mm256_maskstore_pd(a.inv + q, _mm256_castpd_si256(mask), inv);
        inv = _mm256_and_pd(mask, inv);  // a lane past the row may pair i with itself
      }
      const __m256d ex = _mm256_mul_pd(k.rx, inv), ey = _mm256_mul_pd(k.ry, inv);
      const __m256d am = _mm256_and_pd(mask, _mm256_loadu_pd(a.a + q));
      const __m256d ue = _mm256_fmadd_pd(k.ux, ex, _mm256_mul_pd(k.uy, ey));
      th = _mm256_fmadd_pd(am, ue, th);
      if (a.energy) {
        const __m256d bm = _mm256_and_pd(mask, _mm256_loadu_pd(a.b + q));
        const __m256d uu = _mm256_fmadd_pd(k.ux, k.ux, _mm256_fmadd_pd(k.uy, k.uy, _mm256_mul_pd(ue, ue)));
        dev = _mm256_fmadd_pd(bm, uu, dev);
      }
      if constexpr (kPlastic) {
        const __m256d aux = _mm256_mul_pd(am, k.ux), auy = _mm256_mul_pd(am, k.uy);
        axx = _mm256_fmadd_pd(aux, ex, axx);
        axy = _mm256_fmadd_pd(aux, ey, axy);
        ayx = _mm256_fmadd_pd(auy, ex, ayx);
        ayy = _mm256_fmadd_pd(auy, ey, ayy);
      }
      if constexpr (kDamped) {
        const Quad vj = load_records(a.rates, a.j + q);
        const __m256d wij = _mm256_mul_pd(halfv, _mm256_add_pd(omi, vj.c2));
        const __m256d udx = _mm256_fmadd_pd(wij, k.rr0y, _mm256_sub_pd(vj.c0, vix));
        const __m256d udy = _mm256_fnmadd_pd(wij, k.rr0x, _mm256_sub_pd(vj.c1, viy));
        thd = _mm256_fmadd_pd(am, _mm256_fmadd_pd(udx, ex, _mm256_mul_pd(udy, ey)), thd);
      }
    }
    double* s = a.sums1 + kSums1 * i;
    s[0] = hsum(th);
    s[1] = kDamped ? hsum(thd) : 0.0;
    s[2] = kPlastic ? hsum(axx) : 0.0;
    s[3] = kPlastic ? hsum(axy) : 0.0;
    s[4] = kPlastic ? hsum(ayx) : 0.0;
    s[5] = kPlastic ? hsum(ayy) : 0.0;
    s[6] = a.energy ? hsum(dev) : 0.0;
  }
}

template <bool kPeriodic, bool kDamped, bool kPlastic>
__attribute__((target("avx2,fma"))) void pass2(const Args& a, std::int64_t begin, std::int64_t end) {
  const __m256d period = _mm256_set1_pd(a.period), half = _mm256_set1_pd(0.5 * a.period);
  const __m256d halfv = _mm256_set1_pd(0.5), two = _mm256_set1_pd(2.0), zero = _mm256_setzero_pd();
  const __m256d beta = _mm256_set1_pd(a.beta), dn = _mm256_set1_pd(a.plastic_dn);
  const __m256d dcore = _mm256_set1_pd(a.core_distance);
  for (std::int64_t i = begin; i < end; ++i) {
    const Centre ci = centre(a, i);
    const double* sc = a.scalars + 4 * i;
    const __m256d pi = _mm256_set1_pd(sc[0]), pdi = _mm256_set1_pd(sc[1]), si = _mm256_set1_pd(sc[2]),
                  ki = _mm256_set1_pd(sc[3]);
    __m256d vix = zero, viy = zero, omi = zero;
    if constexpr (kDamped) {
      vix = _mm256_set1_pd(a.rates[4 * i]);
      viy = _mm256_set1_pd(a.rates[4 * i + 1]);
      omi = _mm256_set1_pd(a.rates[4 * i + 2]);
    }
    __m256d mxx = zero, mxy = zero, myx = zero, myy = zero;
    if constexpr (kPlastic) {
      const double* m = a.divergence + 4 * i;
      mxx = _mm256_set1_pd(a.plastic_dn * m[0]);
      mxy = _mm256_set1_pd(a.plastic_dn * m[1]);
      myx = _mm256_set1_pd(a.plastic_dn * m[2]);
      myy = _mm256_set1_pd(a.plastic_dn * m[3]);
    }
    const __m256d inv_vol = _mm256_set1_pd(1.0 / a.volume[i]);
    __m256d fx = zero, fy = zero, tq = zero, gx = zero, gy = zero, tg = zero, core = zero;
    const std::int64_t q_end = a.offset[i + 1];
    for (std::int64_t q = a.offset[i]; q < q_end; q += 4) {
      const std::int64_t left = q_end - q;
      const __m256d mask = left >= 4 ? _mm256_castsi256_pd(_mm256_set1_epi64x(-1)) : lane_mask(left);
      const Quad rj = load_records(a.state, a.j + q);
      const Kin k = kinematics<kPeriodic>(a, ci, rj, q, period, half);
      const __m256d inv = _mm256_and_pd(mask, _mm256_loadu_pd(a.inv + q));
      const __m256d ex = _mm256_mul_pd(k.rx, inv), ey = _mm256_mul_pd(k.ry, inv);
      const __m256d am = _mm256_and_pd(mask, _mm256_loadu_pd(a.a + q));
      const __m256d bm = _mm256_and_pd(mask, _mm256_loadu_pd(a.b + q));
      const __m256d ue = _mm256_fmadd_pd(k.ux, ex, _mm256_mul_pd(k.uy, ey));
      const __m256d gxv = _mm256_fmadd_pd(_mm256_fnmadd_pd(ex, ue, k.ux), inv, ex);
      const __m256d gyv = _mm256_fmadd_pd(_mm256_fnmadd_pd(ey, ue, k.uy), inv, ey);
      const __m256d cru = _mm256_fmsub_pd(k.rx, k.uy, _mm256_mul_pd(k.ry, k.ux));
      const __m256d exu = _mm256_mul_pd(cru, inv);
      const Quad sj = load_records(a.scalars, a.j + q);
      if constexpr (kPlastic) {
        const Quad mj = load_records(a.divergence, a.j + q);
        const __m256d txx = _mm256_fmadd_pd(dn, mj.c0, mxx), txy = _mm256_fmadd_pd(dn, mj.c1, mxy);
        const __m256d tyx = _mm256_fmadd_pd(dn, mj.c2, myx), tyy = _mm256_fmadd_pd(dn, mj.c3, myy);
        const __m256d sex = _mm256_fmadd_pd(txx, ex, _mm256_mul_pd(txy, ey));
        const __m256d sey = _mm256_fmadd_pd(tyx, ex, _mm256_mul_pd(tyy, ey));
        const __m256d sux = _mm256_fmadd_pd(txx, k.ux, _mm256_mul_pd(tyx, k.uy));
        const __m256d suy = _mm256_fmadd_pd(txy, k.ux, _mm256_mul_pd(tyy, k.uy));
        const __m256d esu = _mm256_fmadd_pd(ex, sux, _mm256_mul_pd(ey, suy));
        fx = _mm256_fnmadd_pd(am, _mm256_fmadd_pd(_mm256_fnmadd_pd(ex, esu, sux), inv, sex), fx);
        fy = _mm256_fnmadd_pd(am, _mm256_fmadd_pd(_mm256_fnmadd_pd(ey, esu, suy), inv, sey), fy);
        tq = _mm256_fnmadd_pd(am, _mm256_fmsub_pd(k.rr0x, sey, _mm256_mul_pd(k.rr0y, sex)), tq);
      }
      const __m256d fv = _mm256_mul_pd(am, _mm256_add_pd(pi, sj.c0));
      __m256d bb = bm;
      if constexpr (kPlastic) bb = _mm256_mul_pd(bb, _mm256_mul_pd(halfv, _mm256_add_pd(si, sj.c2)));
      const __m256d cg = _mm256_fmadd_pd(bb, ue, fv);
      fx = _mm256_add_pd(fx, _mm256_fmadd_pd(cg, gxv, _mm256_mul_pd(bb, k.ux)));
      fy = _mm256_add_pd(fy, _mm256_fmadd_pd(cg, gyv, _mm256_mul_pd(bb, k.uy)));
      tq = _mm256_add_pd(tq, _mm256_fmadd_pd(cg, exu, _mm256_mul_pd(bb, cru)));
      if constexpr (kPlastic) {
        // The repulsive core of bonded pairs closer than d_core (rare: tested first).
        const __m256d alive = _mm256_or_pd(_mm256_cmp_pd(am, zero, _CMP_NEQ_OQ), _mm256_cmp_pd(bm, zero, _CMP_NEQ_OQ));
        const __m256d close = _mm256_and_pd(alive, _mm256_cmp_pd(_mm256_mul_pd(dcore, inv), _mm256_set1_pd(1.0), _CMP_GT_OQ));
        if (_mm256_movemask_pd(close) != 0) {
          const __m256d kc = _mm256_div_pd(_mm256_mul_pd(two, _mm256_mul_pd(ki, sj.c3)), _mm256_add_pd(ki, sj.c3));
          const __m256d one = _mm256_set1_pd(1.0);
          const __m256d len = _mm256_div_pd(one, _mm256_blendv_pd(one, inv, close));
          const __m256d gap = _mm256_and_pd(close, _mm256_sub_pd(dcore, len));
          const __m256d push = _mm256_mul_pd(_mm256_mul_pd(kc, gap), inv_vol);
          fx = _mm256_fnmadd_pd(push, ex, fx);
          fy = _mm256_fnmadd_pd(push, ey, fy);
          if (a.energy) core = _mm256_fmadd_pd(_mm256_mul_pd(_mm256_set1_pd(0.25), kc), _mm256_mul_pd(gap, gap), core);
        }
      }
      if constexpr (kDamped) {
        const Quad vj = load_records(a.rates, a.j + q);
        const __m256d wij = _mm256_mul_pd(halfv, _mm256_add_pd(omi, vj.c2));
        const __m256d udx = _mm256_mul_pd(beta, _mm256_fmadd_pd(wij, k.rr0y, _mm256_sub_pd(vj.c0, vix)));
        const __m256d udy = _mm256_mul_pd(beta, _mm256_fnmadd_pd(wij, k.rr0x, _mm256_sub_pd(vj.c1, viy)));
        const __m256d gv = _mm256_mul_pd(am, _mm256_add_pd(pdi, sj.c1));
        const __m256d ude = _mm256_fmadd_pd(udx, ex, _mm256_mul_pd(udy, ey));
        const __m256d hx = _mm256_mul_pd(bm, _mm256_fmadd_pd(ex, ude, udx));
        const __m256d hy = _mm256_mul_pd(bm, _mm256_fmadd_pd(ey, ude, udy));
        gx = _mm256_add_pd(gx, _mm256_fmadd_pd(gv, ex, hx));
        gy = _mm256_add_pd(gy, _mm256_fmadd_pd(gv, ey, hy));
        tg = _mm256_add_pd(tg, _mm256_fmsub_pd(k.rx, hy, _mm256_mul_pd(k.ry, hx)));
      }
    }
    double* s = a.sums2 + kSums2 * i;
    s[0] = hsum(fx);
    s[1] = hsum(fy);
    s[2] = hsum(tq);
    s[3] = kDamped ? hsum(gx) : 0.0;
    s[4] = kDamped ? hsum(gy) : 0.0;
    s[5] = kDamped ? hsum(tg) : 0.0;
    s[6] = a.energy ? hsum(core) : 0.0;
  }
}

using Pass = void (*)(const Args&, std::int64_t, std::int64_t);

/// The variants, indexed by 4 periodic + 2 damped + plastic.
constexpr Pass kPass1[8] = {pass1<false, false, false>, pass1<false, false, true>, pass1<false, true, false>,
                            pass1<false, true, true>,   pass1<true, false, false>,  pass1<true, false, true>,
                            pass1<true, true, false>,   pass1<true, true, true>};
constexpr Pass kPass2[8] = {pass2<false, false, false>, pass2<false, false, true>, pass2<false, true, false>,
                            pass2<false, true, true>,   pass2<true, false, false>,  pass2<true, false, true>,
                            pass2<true, true, false>,   pass2<true, true, true>};

int variant(bool periodic, bool damped, bool plastic) {
  return 4 * static_cast<int>(periodic) + 2 * static_cast<int>(damped) + static_cast<int>(plastic);
}

#undef EMBANK_AVX2

}  // namespace

void pass1_avx2(const Args& args, bool periodic, bool damped, bool plastic, std::int64_t begin,
                std::int64_t end) {
  kPass1[variant(periodic, damped, plastic)](args, begin, end);
}

void pass2_avx2(const Args& args, bool periodic, bool damped, bool plastic, std::int64_t begin,
                std::int64_t end) {
  kPass2[variant(periodic, damped, plastic)](args, begin, end);
}

}  // namespace embank::solver::kernel
