// One triangle covering the viewport (glray): every pixel gets a fragment, which computes its own ray. Drawn with
// glDrawArrays(GL_TRIANGLES, 0, 3) and no vertex attributes.
void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));  // (0,0), (2,0), (0,2)
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
