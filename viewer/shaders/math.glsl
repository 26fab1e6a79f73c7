// Constants and small float32 helpers shared by the shading files. No uniforms.

const float PI = 3.14159265358979;
const float TWO_PI = 6.28318530717959;
const float INV_PI = 0.318309886183791;
const float INV_TWO_PI = 0.159154943091895;

// Half-vector guard of spec eq. (17) and DESIGN §5: below this |l + v|² the half vector is
// undefined (l = −v) and the BRDF is 0.
const float HALF_VECTOR_MIN2 = 1e-12;

// log1p switches from the series to log() here. |y| = |x/(2 + x)| ≤ 1/3 on (−0.5, 0.5), so the
// seven series terms below leave a truncation error of (1/9)^7 / 15 = 1.4e-8, under float32's
// half ulp; past 0.5, 1 + x is exact (Sterbenz) or its rounding is below 4e-8 relative.
const float LOG1P_SERIES_MAX = 0.5;

// 1 + y²/3 + y⁴/5 + … + y¹²/13: atanh(y)/y by its Taylor series (Horner, y2 = y²).
float atanhSeriesRatio(float y2)
{
    return 1.0 + y2 * (1.0 / 3.0 + y2 * (1.0 / 5.0 + y2 * (1.0 / 7.0 + y2 * (1.0 / 9.0
         + y2 * (1.0 / 11.0 + y2 * (1.0 / 13.0))))));
}

// log(1 + x) to float32 accuracy for x > −1. GLSL has no log1p, and the trick
// log(u) − ((u − 1) − x)/u with u = 1 + x only repairs the rounding of u: it still needs log()
// to be accurate relative to its tiny result near u = 1, which GLSL 4.50 §4.7.1 does not promise
// (only an absolute error of 2^-21 on [0.5, 2]). So |x| < 0.5 uses log1p(x) = 2 atanh(x/(2 + x))
// by its series, which needs no log() at all; the rest calls log(). Measured on llvmpipe (Mesa
// 22.3): log(1 + x) and that trick are off by up to 2.4× for |x| < 1e-3 and 9.5e-5 relative on
// [1e-3, 0.5); this function stays within 2.0e-7 relative on (−0.99, 1].
float log1pAccurate(float x)
{
    if (abs(x) < LOG1P_SERIES_MAX) {
        float y = x / (2.0 + x);
        return 2.0 * y * atanhSeriesRatio(y * y);
    }
    return log(1.0 + x);
}

// L(s) = log1p(−s)/s with L(0) = −1; spec eq. (6). s = ρ² ∈ [0, 1]; z2 = 1 − s is passed in
// because callers know it without cancellation (h.z², spec eq. (26)), which matters near the rim.
// The series branch folds the division: log1p(−s)/s = −2 atanhSeriesRatio(y²)/(2 − s),
// y = s/(2 − s), so the pole s = 0 needs no special case.
float log1pRatio(float s, float z2)
{
    if (s < LOG1P_SERIES_MAX) {
        float y = s / (2.0 - s);
        return -2.0 * atanhSeriesRatio(y * y) / (2.0 - s);
    }
    return log(z2) / s;
}

// exp(x) − 1 to float32 accuracy (GLSL has no expm1): a Taylor polynomial for |x| < 0.1, whose
// first omitted term x⁶/720 is 1.4e-8 relative there; exp(x) − 1 beyond loses under one digit.
const float EXPM1_SERIES_MAX = 0.1;

float expm1Accurate(float x)
{
    if (abs(x) < EXPM1_SERIES_MAX)
        return x * (1.0 + x * (1.0 / 2.0 + x * (1.0 / 6.0 + x * (1.0 / 24.0 + x * (1.0 / 120.0)))));
    return exp(x) - 1.0;
}

// R(θ) p with cs = (cos θ, sin θ): counter-clockwise rotation of spec eq. (3).
vec2 rotate2(vec2 p, vec2 cs)
{
    return vec2(cs.x * p.x - cs.y * p.y, cs.y * p.x + cs.x * p.y);
}

// R(−θ) p: tangent frame → anisotropy frame (spec eq. (4)).
vec2 unrotate2(vec2 p, vec2 cs)
{
    return vec2(cs.x * p.x + cs.y * p.y, -cs.y * p.x + cs.x * p.y);
}
