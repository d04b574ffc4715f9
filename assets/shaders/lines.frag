#version 330 core
uniform vec4 u_color;
layout(location = 0) out vec4 o_color;
layout(location = 1) out uint o_body_id;
void main() {
  o_color = u_color;
  o_body_id = 0u;
}
