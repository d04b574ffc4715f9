#version 330 core
// Bodies: ambient + Lambert + a little Blinn-Phong; writes colour and body id.
in vec3 v_position_w;
in vec3 v_normal_w;
uniform vec3 u_color;
uniform uint u_body_id;
uniform vec3 u_light_dir_w;  // unit vector towards the light
uniform vec3 u_eye_w;
layout(location = 0) out vec4 o_color;
layout(location = 1) out uint o_body_id;
void main() {
  vec3 n = normalize(v_normal_w);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(u_eye_w - v_position_w);
  float diffuse = max(dot(n, u_light_dir_w), 0.0);
  float specular = pow(max(dot(n, normalize(u_light_dir_w + v)), 0.0), 48.0) * 0.12;
  vec3 c = u_color * (0.35 + 0.65 * diffuse) + vec3(specular);
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
  o_body_id = u_body_id;
}
