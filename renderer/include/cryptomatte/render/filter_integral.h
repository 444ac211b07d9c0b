// The pixel filter integrated over a polygon: how much of a pixel's weight a visible piece
// of a surface carries, for the scanline method. Box and triangle are exact to rounding;
// Gaussian and Blackman–Harris use Gauss–Legendre quadrature along the polygon's edges,
// within 1e-5 of the pixel's weight (tests/test_renderer_scanline.cpp measures it).
#pragma once

#include <cryptomatte/render/filter.h>
#include <cryptomatte/render/polygon.h>

namespace cryptomatte::render {

// ∫∫ over `polygon` of filter(x − centre.x, y − centre.y) dx dy.
//  - box: the area of the polygon within the filter's square;
//  - triangle: the polygon clipped to the square and cut into quadrants about the centre, where
//    the tent is a quadratic polynomial, which the edge-midpoint rule integrates exactly over
//    each triangle of a fan;
//  - Gaussian (radial, cut at the radius): in polar form, ∮ F(ρ) dθ with F the closed-form
//    radial integral; each edge is cut where it crosses the filter's circle, the parts outside
//    it are F(R)·Δθ exactly, and those inside are 2- to 5-point Gauss–Legendre (by length) on pieces
//    of at most 1.5 times the radius;
//  - Blackman–Harris (separable): by Green's theorem, ∮ K(x) k(y) dy with K the closed-form
//    integral of one lobe, over the polygon clipped to the square, 8-point Gauss–Legendre on
//    pieces of each edge no longer than 2 pixels.
double integrate_filter(const Filter& filter, const ConvexPolygon& polygon, const Point2& centre);

}  // namespace cryptomatte::render
