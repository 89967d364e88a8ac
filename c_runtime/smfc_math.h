/*
 * smfc_math.h -- the generated code's own float32 exp, sin, cos, tanh, sqrt and pow, so that a
 * float32 controller gives the same bits on every IEEE-754 target (host x86-64 and a
 * soft-float Cortex-M3): only +, -, *, / and int <-> float conversions are used, each
 * correctly rounded in IEEE single precision (build with -ffp-contract=off, no -ffast-math,
 * FLT_EVAL_METHOD == 0). C libraries differ in the last bit (newlib's expf vs glibc's), so
 * libm is never called by a float32 build.
 *
 * Accuracy against float64 math (asserted by tests/test_fixed_point.py on dense grids):
 *   smfc_exp_f32   <= 1.5 ulp (Cody-Waite ln 2 reduction, degree-7 Taylor, 2^k by the exponent)
 *   smfc_sin_f32, smfc_cos_f32  <= 2.5 ulp for every finite x (3-part Cody-Waite pi/2
 *                  reduction up to |x| = 200, exact Payne-Hanek reduction above; degree 9/10
 *                  Taylor on [-pi/4, pi/4])
 *   smfc_tanh_f32  <= 3 ulp (odd Taylor polynomial below 0.25, (1 - e^-2x) / (1 + e^-2x) above)
 *   smfc_sqrt_f32  correctly rounded (integer square root of the mantissa): equals IEEE sqrt
 *   smfc_log_f32   <= 2 ulp (the atanh series of smfc_log2_f32, ln 2 in two parts)
 *   smfc_atan2_f32 <= 3 ulp (octant reduction, degree-17 Taylor on [-tan(pi/8), tan(pi/8)])
 *   smfc_floor_f32 exact
 *   smfc_pow_f32   x >= 0 only (Bell MFs): 2^(y log2 x), <= 2^-17 relative (log2 rounding
 *                  scaled by |y log2 x|)
 * Header-only (static inline) so that the file list of a build does not change. The _f32
 * suffix: these work on float in any configuration (smfc_runtime.h's naming rule); float32
 * builds reach them through the smfc_<fn>_f wrappers of smfc_runtime.h.
 */
#ifndef SMFC_MATH_H
#define SMFC_MATH_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef union {
    float f;
    uint32_t u;
} smfc_pun_f32;

static inline float smfc_from_bits_f32(uint32_t u)
{
    smfc_pun_f32 b;
    b.u = u;
    return b.f;
}

static inline uint32_t smfc_bits_f32(float f)
{
    smfc_pun_f32 b;
    b.f = f;
    return b.u;
}

/* 1 if x is neither NaN nor infinite (exponent field not all ones) */
static inline int smfc_isfinite_f32(float x)
{
    return (smfc_bits_f32(x) & 0x7F800000u) != 0x7F800000u ? 1 : 0;
}

/* x rounded to the nearest integer (ties away from zero), |x| < 2^62 */
static inline int64_t smfc_nearest_f32(float x)
{
    return x >= 0.0f ? (int64_t)(x + 0.5f) : -(int64_t)(0.5f - x);
}

/* smfc_nearest_f32 for |x| < 2^31 in int32 arithmetic (the same value; on a target without an
 * FPU, float <-> int64 conversions go through double helpers); the sign read from the bits
 * (x = -0.0 takes the second branch, which gives the same 0) */
static inline int32_t smfc_nearest32_f32(float x)
{
    return (smfc_bits_f32(x) & 0x80000000u) == 0u ? (int32_t)(x + 0.5f) : -(int32_t)(0.5f - x);
}

/* 2^k as a float for -126 <= k <= 127 */
static inline float smfc_pow2_f32(int32_t k)
{
    return smfc_from_bits_f32((uint32_t)(k + 127) << 23);
}

/* p * 2^k for any k (p in [0.5, 2]) */
static inline float smfc_ldexp_f32(float p, int32_t k)
{
    if (k > 127) {
        return p * smfc_pow2_f32(127) * smfc_pow2_f32(k - 127);
    }
    if (k < -126) {
        return p * smfc_pow2_f32(k + 64) * smfc_pow2_f32(-64);
    }
    return p * smfc_pow2_f32(k);
}

/* e^r for |r| <= 0.35: degree-7 Taylor polynomial (truncation < 5e-9 relative) */
static inline float smfc_exp_poly_f32(float r)
{
    float p = 1.98412698e-4f;     /* 1/5040 */
    p = 1.38888889e-3f + r * p;   /* 1/720 */
    p = 8.33333333e-3f + r * p;   /* 1/120 */
    p = 4.16666667e-2f + r * p;   /* 1/24 */
    p = 1.66666667e-1f + r * p;   /* 1/6 */
    p = 0.5f + r * p;
    p = 1.0f + r * p;
    return 1.0f + r * p;
}

/* The range tests compare bits (integer compares: the same outcome as the float compares for
 * every non-NaN x, the bits of a negative float growing with its magnitude); 2^k is added to
 * the exponent field when the result is normal (-125 <= k <= 127 with p in [0.70, 1.42]: the
 * product p 2^k is exact then, so the bits are the multiplication's). */
static inline float smfc_exp_f32(float x)
{
    const uint32_t u = smfc_bits_f32(x);
    int32_t k;
    float kf;
    float r;
    float p;
    if ((u & 0x7FFFFFFFu) > 0x7F800000u) { /* NaN */
        return x;
    }
    if ((int32_t)u > (int32_t)0x42B17218) { /* x > 88.7228393f */
        return smfc_from_bits_f32(0x7F800000u); /* +inf */
    }
    if (u > 0xC2CFF1B5u) { /* x < -103.972084f */
        return 0.0f;
    }
    k = smfc_nearest32_f32(x * 1.44269504f);
    kf = (float)k;
    /* ln 2 = 0.693145751953125 (16 bits, k * hi exact) + 1.42860677e-6 */
    r = (x - kf * 0.693145751953125f) - kf * 1.42860677e-6f;
    p = smfc_exp_poly_f32(r);
    if (k >= -125 && k <= 127) {
        return smfc_from_bits_f32(smfc_bits_f32(p) + ((uint32_t)k << 23));
    }
    return smfc_ldexp_f32(p, k);
}

/* sin r and cos r for |r| <= pi/4 (Taylor, truncation < 3e-9 / 1.1e-10) */
static inline float smfc_sin_poly_f32(float r)
{
    const float z = r * r;
    float p = 2.75573192e-6f;        /* 1/9! */
    p = -1.98412698e-4f + z * p;     /* -1/7! */
    p = 8.33333333e-3f + z * p;      /* 1/5! */
    p = -1.66666667e-1f + z * p;     /* -1/3! */
    return r + (r * z) * p;
}

static inline float smfc_cos_poly_f32(float r)
{
    const float z = r * r;
    float p = -2.75573192e-7f;       /* -1/10! */
    p = 2.48015873e-5f + z * p;      /* 1/8! */
    p = -1.38888889e-3f + z * p;     /* -1/6! */
    p = 4.16666667e-2f + z * p;      /* 1/4! */
    p = -0.5f + z * p;
    return 1.0f + z * p;
}

/* Exact reduction of a finite |x| > 200 (Payne-Hanek): x = m 2^e with an integer m < 2^24,
 * and x 2/pi = m sum b_i 2^(e - i); the bits i <= e - 2 only add multiples of 4, so a window of
 * 96 bits of 2/pi from bit max(1, e - 1) on gives k mod 4 and r = x - k pi/2, |r| <= pi/4,
 * to within 2^-70 of the exact reduction (far below float32's worst case of |r| ~ 2^-28). */
static inline float smfc_reduce_pio2_f32(float x, int64_t *k)
{
    /* 2/pi in binary, 32 bits per word (bits 1..256 of its fraction) */
    static const uint32_t two_over_pi[8] = {
        0xA2F9836Eu, 0x4E441529u, 0xFC2757D1u, 0xF534DDC0u,
        0xDB629599u, 0x3C439041u, 0xFE5163ABu, 0xDEBBC561u
    };
    const uint32_t u = smfc_bits_f32(x);
    const uint64_t m = (uint64_t)((u & 0x007FFFFFu) | 0x00800000u);
    const int32_t e = (int32_t)((u >> 23) & 0xFFu) - 150;
    const uint32_t skip = e >= 2 ? (uint32_t)(e - 2) : 0u;
    const uint32_t word = skip / 32u;
    const uint32_t bit = skip % 32u;
    const uint32_t point = e >= 2 ? 94u : (uint32_t)(96 - e); /* the binary point of m W */
    uint32_t w[3];
    uint64_t c;
    uint64_t lo;
    uint64_t hi;
    uint64_t v;
    int64_t f;
    uint32_t j;
    float fh;
    float fl;
    float r;
    uint32_t i;
    for (i = 0u; i < 3u; ++i) {
        w[i] = two_over_pi[word + i] << bit;
        if (bit != 0u) {
            w[i] |= two_over_pi[word + i + 1u] >> (32u - bit);
        }
    }
    /* m W as hi:lo, 120 bits, one 24 x 32-bit product per word */
    c = m * w[2];
    lo = c & 0xFFFFFFFFu;
    c = m * w[1] + (c >> 32);
    lo |= c << 32;
    hi = m * w[0] + (c >> 32);
    /* the 64 bits below bit point + 2: k mod 4 on top, then 62 bits of the fraction */
    v = (lo >> (point - 62u)) | (hi << (126u - point));
    j = (uint32_t)(v >> 62);
    f = (int64_t)(v & 0x3FFFFFFFFFFFFFFFu);
    if (f >= (int64_t)0x2000000000000000) { /* fraction >= 1/2: the next k, r < 0 */
        f -= (int64_t)0x4000000000000000;
        j += 1u;
    }
    /* r = f 2^-62 pi/2, pi/2 = 1.57079637f - 4.37113883e-8f, f = fh + fl */
    fh = (float)f;
    fl = (float)(f - (int64_t)fh);
    r = fh * 1.57079637e+00f;
    r = r + (fh * -4.37113883e-08f + fl * 1.57079637e+00f);
    r = r * 2.16840434e-19f; /* 2^-62, exact */
    *k = (int64_t)(j & 3u);
    if ((u & 0x80000000u) != 0u) {
        *k = -*k;
        r = -r;
    }
    return r;
}

/* sin (shift = 0) or cos (shift = 1) of x: x = k pi/2 + r, quadrant (k + shift) mod 4 */
static inline float smfc_sincos_f32(float x, uint32_t shift)
{
    int64_t k;
    float kf;
    float r;
    uint32_t q;
    if (!smfc_isfinite_f32(x)) {
        return smfc_from_bits_f32(0x7FC00000u); /* NaN */
    }
    if ((smfc_bits_f32(x) & 0x7FFFFFFFu) > 0x43480000u) { /* |x| > 200 */
        r = smfc_reduce_pio2_f32(x, &k);
    } else {
        k = smfc_nearest_f32(x * 0.636619772f);
        kf = (float)k;
        /* pi/2 in three parts of <= 17 significant bits (fdlibm's pio2_1, pio2_2, pio2_3):
         * kf * pio2_1 is exact for |k| < 2^7 */
        r = ((x - kf * 1.57078552e+00f) - kf * 1.08042732e-05f) - kf * 6.07709438e-11f;
    }
    q = ((uint32_t)((uint64_t)k & 3u) + shift) & 3u;
    switch (q) {
    case 0u:
        return smfc_sin_poly_f32(r);
    case 1u:
        return smfc_cos_poly_f32(r);
    case 2u:
        return -smfc_sin_poly_f32(r);
    default:
        return -smfc_cos_poly_f32(r);
    }
}

static inline float smfc_sin_f32(float x) { return smfc_sincos_f32(x, 0u); }

static inline float smfc_cos_f32(float x) { return smfc_sincos_f32(x, 1u); }

static inline float smfc_tanh_f32(float x)
{
    const float a = x < 0.0f ? -x : x;
    float y;
    if (x != x) {
        return x;
    }
    if (a >= 9.0f) {
        y = 1.0f;
    } else if (a < 0.25f) {
        /* x - x^3/3 + 2x^5/15 - 17x^7/315 + 62x^9/2835 - 1382x^11/155925 */
        const float z = a * a;
        float p = -8.86323552e-3f;
        p = 2.18694885e-2f + z * p;
        p = -5.39682540e-2f + z * p;
        p = 1.33333333e-1f + z * p;
        p = -3.33333333e-1f + z * p;
        y = a + (a * z) * p;
    } else {
        const float t = smfc_exp_f32(-2.0f * a);
        y = (1.0f - t) / (1.0f + t);
    }
    return x < 0.0f ? -y : y;
}

/* floor(sqrt(m)) for m < 2^50 */
static inline uint64_t smfc_isqrt50_f32(uint64_t m)
{
    uint64_t res = 0u;
    uint64_t bit = (uint64_t)1 << 50u;
    while (bit > m) {
        bit >>= 2u;
    }
    while (bit != 0u) {
        if (m >= res + bit) {
            m -= res + bit;
            res = (res >> 1u) + bit;
        } else {
            res >>= 1u;
        }
        bit >>= 2u;
    }
    return res;
}

/* correctly rounded sqrt (round to nearest), NaN for x < 0 */
static inline float smfc_sqrt_f32(float x)
{
    const uint32_t u = smfc_bits_f32(x);
    int32_t e = (int32_t)((u >> 23) & 0xFFu);
    uint64_t m = (uint64_t)(u & 0x7FFFFFu);
    uint64_t s;
    uint64_t q;
    if (x != x || x == 0.0f || u == 0x7F800000u) {
        return x; /* NaN, +-0, +inf */
    }
    if (x < 0.0f) {
        return smfc_from_bits_f32(0x7FC00000u);
    }
    if (e == 0) { /* subnormal: normalise */
        e = 1;
        while ((m & 0x800000u) == 0u) {
            m <<= 1;
            --e;
        }
    } else {
        m |= 0x800000u;
    }
    e -= 127; /* x = m 2^(e - 23), 2^23 <= m < 2^24 */
    if (e % 2 != 0) {
        m <<= 1;
        --e;
    }
    s = smfc_isqrt50_f32(m << 25); /* in [2^24, 2^25) */
    q = (s >> 1) + (s & 1u);   /* 24 bits, rounded (no ties: m 2^25 is never an odd square) */
    return smfc_from_bits_f32((uint32_t)((uint64_t)(e / 2 + 127) << 23) + (uint32_t)(q - 0x800000u));
}

/* x = 2^e m, m in [sqrt(1/2), sqrt(2)), for finite x > 0: returns atanh(s) = ln(m) / 2,
 * s = (m - 1) / (m + 1), by its series to s^9 (|s| <= 0.172: truncation < 2e-9 relative) */
static inline float smfc_log_parts_f32(float x, int32_t *e_out)
{
    uint32_t u = smfc_bits_f32(x);
    int32_t e;
    float m;
    float s;
    float z;
    float p;
    if ((u & 0x7F800000u) == 0u) { /* subnormal */
        x = x * 16777216.0f;
        u = smfc_bits_f32(x);
        e = (int32_t)((u >> 23) & 0xFFu) - 127 - 24;
    } else {
        e = (int32_t)((u >> 23) & 0xFFu) - 127;
    }
    m = smfc_from_bits_f32((u & 0x7FFFFFu) | 0x3F800000u);
    if (m > 1.41421356f) {
        m = 0.5f * m;
        ++e;
    }
    s = (m - 1.0f) / (m + 1.0f);
    z = s * s;
    p = 1.11111111e-1f;           /* 1/9 */
    p = 1.42857143e-1f + z * p;   /* 1/7 */
    p = 2.0e-1f + z * p;          /* 1/5 */
    p = 3.33333333e-1f + z * p;   /* 1/3 */
    *e_out = e;
    return s + (s * z) * p;
}

/* log2 x for finite x > 0 */
static inline float smfc_log2_f32(float x)
{
    int32_t e;
    const float h = smfc_log_parts_f32(x, &e);
    /* 2 atanh(s) / ln 2 */
    return (float)e + h * 2.88539008f;
}

/* natural log: -inf at 0, NaN below 0 and for NaN, +inf at +inf */
static inline float smfc_log_f32(float x)
{
    int32_t e;
    float h;
    if (!(x > 0.0f)) {
        return x == 0.0f ? smfc_from_bits_f32(0xFF800000u) : smfc_from_bits_f32(0x7FC00000u);
    }
    if (!smfc_isfinite_f32(x)) {
        return x;
    }
    h = smfc_log_parts_f32(x, &e);
    /* e ln 2 (ln 2 = 0.693145751953125 + 1.42860677e-6, e * hi exact) + 2 atanh(s) */
    return (float)e * 0.693145751953125f + ((float)e * 1.42860677e-6f + 2.0f * h);
}

/* floor: exact (|x| >= 2^23, inf and NaN are returned as they are) */
static inline float smfc_floor_f32(float x)
{
    float t;
    if (!(x > -8388608.0f && x < 8388608.0f)) {
        return x;
    }
    t = (float)(int32_t)x; /* truncated toward zero, exact */
    return t > x ? t - 1.0f : t;
}

/* atan t for |t| <= tan(pi/8): odd Taylor polynomial to t^17 (truncation < 7e-9 relative) */
static inline float smfc_atan_poly_f32(float t)
{
    const float z = t * t;
    float p = 5.88235294e-2f;        /* 1/17 */
    p = -6.66666667e-2f + z * p;     /* -1/15 */
    p = 7.69230769e-2f + z * p;      /* 1/13 */
    p = -9.09090909e-2f + z * p;     /* -1/11 */
    p = 1.11111111e-1f + z * p;      /* 1/9 */
    p = -1.42857143e-1f + z * p;     /* -1/7 */
    p = 2.0e-1f + z * p;             /* 1/5 */
    p = -3.33333333e-1f + z * p;     /* -1/3 */
    return t + (t * z) * p;
}

/* atan2(y, x) in [-pi, pi] with C's signed zeros and infinities: the ratio of the smaller to
 * the larger magnitude t in [0, 1], atan t = pi/4 + atan((t - 1) / (t + 1)) above tan(pi/8),
 * then the octant and quadrant */
static inline float smfc_atan2_f32(float y, float x)
{
    const float ax = x < 0.0f ? -x : x;
    const float ay = y < 0.0f ? -y : y;
    const int xneg = (smfc_bits_f32(x) >> 31) != 0u;
    const int yneg = (smfc_bits_f32(y) >> 31) != 0u;
    float r;
    if (x != x || y != y) {
        return smfc_from_bits_f32(0x7FC00000u);
    }
    if (ax == ay && !smfc_isfinite_f32(ax)) {
        r = 0.785398163f; /* both infinite: pi/4 */
    } else if (ay == 0.0f) {
        r = 0.0f;
    } else {
        const int swap = ay > ax;
        const float t = swap ? ax / ay : ay / ax;
        r = t > 0.414213562f ? 0.785398163f + smfc_atan_poly_f32((t - 1.0f) / (t + 1.0f))
                             : smfc_atan_poly_f32(t);
        if (swap) {
            r = 1.57079633f - r;
        }
    }
    if (xneg) {
        r = 3.14159265f - r;
    }
    return yneg ? -r : r;
}

/* x^y for x >= 0 (NaN for x < 0 unless y is 0), y finite */
static inline float smfc_pow_f32(float x, float y)
{
    float t;
    int64_t k;
    float f;
    if (y == 0.0f) {
        return 1.0f;
    }
    if (x != x || y != y || x < 0.0f) {
        return smfc_from_bits_f32(0x7FC00000u);
    }
    if (x == 0.0f) {
        return y > 0.0f ? 0.0f : smfc_from_bits_f32(0x7F800000u);
    }
    if (!smfc_isfinite_f32(x)) {
        return y > 0.0f ? x : 0.0f;
    }
    t = y * smfc_log2_f32(x);
    if (t > 128.0f) {
        return smfc_from_bits_f32(0x7F800000u);
    }
    if (t < -150.0f) {
        return 0.0f;
    }
    k = smfc_nearest_f32(t);
    f = t - (float)k; /* exact, |f| <= 1/2 */
    return smfc_ldexp_f32(smfc_exp_poly_f32(f * 0.693147181f), (int32_t)k);
}

#ifdef __cplusplus
}
#endif

#endif /* SMFC_MATH_H */
