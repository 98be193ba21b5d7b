#version 450
// Benchmark floor: a constant colour, the cost of rasterising and writing the pixels alone.
#include "stage_inputs.glsl"

void main() {
    out_color = vec4(0.5, 0.5, 0.5, 1.0);
}
