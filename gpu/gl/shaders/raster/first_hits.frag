// The mesh method's first hits by the raster pipeline (fragment stage): the nearest triangle's
// index per pixel (the depth test keeps the nearest), -1 where none covers the pixel's centre.
// See first_hits.vert.

layout(location = 0) out int triangle;

void main() {
    triangle = gl_PrimitiveID;
}
