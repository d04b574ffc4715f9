#version 330 core
// Bodies: world-space position and normal for lighting.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_proj;
out vec3 v_position_w;
out vec3 v_normal_w;
void main() {
  vec4 p_w = u_model * vec4(a_position, 1.0);
  v_position_w = p_w.xyz;
  v_normal_w = u_normal_matrix * a_normal;
  gl_Position = u_view_proj * p_w;
}
