#version 450
// True reflective bump mapping with the reflect stage in explicit fp16 arithmetic (needs the
// shaderFloat16 feature; NotSupported without it).
#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require
#define REFLECT_FP16
#include "reflect_program.glsl"
