// Colour for the MGF import: CIE 1931 chromaticities (MGF's `cxy`, `cspec`, `cct`, `cmix`) to
// the linear RGB hrad solves in.
//
// RGB primaries and white point: R (0.640, 0.330), G (0.290, 0.600), B (0.150, 0.060), white
// the equal-energy point E (1/3, 1/3) -- the standard primaries of Radiance, which MGF comes
// from, and of RenderPark. With white E, MGF's neutral colour (cxy 1/3 1/3, the default) is
// R = G = B, so a grey `rd 0.6` is the reflectance 0.6 in every channel. A colour of luminance
// Y (reflectance, or luminous emittance) becomes the RGB whose luminance on these primaries is
// Y: Y = 0.2651 R + 0.6701 G + 0.0648 B.
//
// Colour-matching functions: the multi-lobe Gaussian fit of the CIE 1931 2-degree observer by
// Wyman, Sloan and Shirley, "Simple Analytic Approximations to the CIE XYZ Color Matching
// Functions", JCGT 2(2), 2013 (within about 1% of the tabulated functions, which moves a
// chromaticity by about 0.001).
#pragma once

#include <vector>

#include "scene/geometry.h"

namespace hrad {

// MGF's `ed` is a luminous emittance in lm/m^2; hrad's emitted radiosity E is in W/m^2. The
// factor is the luminous efficacy of equal-energy white, 183.07 lm/W (RenderPark's
// WHITE_EFFICACY): E = RGB(ed) / 183.07.
inline constexpr double kWhiteEfficacy = 183.07;

struct Chromaticity {
  double x = 1.0 / 3, y = 1.0 / 3;
};

// CIE x-bar, y-bar, z-bar at a wavelength in nm (Wyman et al. 2013).
Eigen::Vector3d colour_matching(double lambda_nm);

// The chromaticity of a spectrum sampled evenly from lambda_min to lambda_max nm (MGF `cspec`),
// linear between samples and zero outside. Samples may be negative (a basis spectrum, to be
// mixed); its luminance may then be negative too. Throws std::invalid_argument if its luminance
// or X + Y + Z is zero (every sample zero, or only outside the visible range).
Chromaticity spectrum_chromaticity(double lambda_min, double lambda_max,
                                   const std::vector<double>& samples);

// A black body at this temperature in kelvin (MGF `cct`), Planck's law over 380-780 nm.
Chromaticity blackbody_chromaticity(double kelvin);

// Colours of luminance weights[i] and chromaticities c[i], added (MGF `cmix`: the weights are
// luminances, the sum is taken in XYZ; as mixing the spectra, since both are linear). Throws
// std::invalid_argument if the sum has no luminance.
Chromaticity mix_chromaticities(const std::vector<double>& weights,
                                const std::vector<Chromaticity>& c);

// Linear RGB of chromaticity c at luminance Y on the primaries above (may leave [0, 1] for a
// saturated colour: the caller clamps and reports).
RGB chromaticity_to_rgb(const Chromaticity& c, double Y);

}  // namespace hrad
