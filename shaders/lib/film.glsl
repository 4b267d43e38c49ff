// Image pixels as pixels of the camera's whole frame (scene_types.h: Camera). A render of a window
// (--crop) traces each of its pixels as the whole frame's render traces that pixel: the same camera
// ray, and random streams keyed by the frame pixel, never by the pixel's place in the window.
#ifndef FILM_GLSL
#define FILM_GLSL
#include "lib/common.glsl"

uvec2 framePixel(Camera cam, uint imagePixel) {
  return cam.windowOrigin + uvec2(imagePixel % cam.windowSize.x, imagePixel / cam.windowSize.x);
}

// The key of an image pixel's random streams: its index in the whole frame (the image index itself
// when the image is the whole frame).
uint pixelStreamKey(Camera cam, uint imagePixel) {
  uvec2 p = framePixel(cam, imagePixel);
  return p.y * cam.frameSize.x + p.x;
}

// The image pixel a point of the whole frame's raster falls on, if the window holds it.
bool imagePixelAt(Camera cam, vec2 raster, out uint imagePixel) {
  if (any(lessThan(raster, vec2(0.0))) || any(greaterThanEqual(raster, vec2(cam.frameSize)))) return false;
  uvec2 p = min(uvec2(raster), cam.frameSize - 1u);
  if (any(lessThan(p, cam.windowOrigin)) || any(greaterThanEqual(p, cam.windowOrigin + cam.windowSize))) return false;
  uvec2 q = p - cam.windowOrigin;
  imagePixel = q.y * cam.windowSize.x + q.x;
  return true;
}

#endif
