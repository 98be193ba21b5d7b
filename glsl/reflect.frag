#version 450
// True reflective bump mapping in fp32; the formulation of the reflect stage is a
// specialization constant (division, normalize + reflect(), division-free).
#include "reflect_program.glsl"
