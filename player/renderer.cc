#include "player/renderer.h"

#include <stb/stb_image.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "player/gl.h"

namespace p25::player {
namespace {

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_color;
layout(location = 4) in uvec4 a_joints0;
layout(location = 5) in uvec4 a_joints1;
layout(location = 6) in vec4 a_weights0;
layout(location = 7) in vec4 a_weights1;
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform bool u_skinned;
uniform samplerBuffer u_joints;
out vec3 v_pos;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
mat4 Joint(uint j) {
  int b = int(j) * 4;
  return mat4(texelFetch(u_joints, b), texelFetch(u_joints, b + 1), texelFetch(u_joints, b + 2),
              texelFetch(u_joints, b + 3));
}
void main() {
  mat4 m = u_model;  // for a skinned mesh only the up-axis turn, after the joint blend
  if (u_skinned) {
    float ws = dot(a_weights0, vec4(1.0)) + dot(a_weights1, vec4(1.0));
    if (ws > 0.0) {
      m = a_weights0.x * Joint(a_joints0.x) + a_weights0.y * Joint(a_joints0.y) +
          a_weights0.z * Joint(a_joints0.z) + a_weights0.w * Joint(a_joints0.w) +
          a_weights1.x * Joint(a_joints1.x) + a_weights1.y * Joint(a_joints1.y) +
          a_weights1.z * Joint(a_joints1.z) + a_weights1.w * Joint(a_joints1.w);
      m = u_model * m;
    }
  }
  vec4 wp = m * vec4(a_pos, 1.0);
  v_pos = wp.xyz;
  v_normal = transpose(inverse(mat3(m))) * a_normal;
  v_uv = a_uv;
  v_color = a_color;
  gl_Position = u_proj * u_view * wp;
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec3 v_pos;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
uniform vec3 u_eye;
uniform vec3 u_view_dir;
uniform vec4 u_diffuse;
uniform vec3 u_specular;
uniform vec3 u_emissive;
uniform float u_shininess;
uniform bool u_lit;
uniform bool u_textured;
uniform bool u_flip_v;
uniform bool u_silhouette;
uniform sampler2D u_texture;
out vec4 frag;
void main() {
  if (u_silhouette) {
    frag = vec4(1.0);
    return;
  }
  vec4 base = u_diffuse * v_color;
  if (u_textured) {
    vec2 uv = u_flip_v ? vec2(v_uv.x, 1.0 - v_uv.y) : v_uv;
    base *= texture(u_texture, uv);
  }
  if (!u_lit) {
    frag = vec4(base.rgb + u_emissive, base.a);
    return;
  }
  vec3 n = normalize(v_normal);
  vec3 l = -normalize(u_view_dir);
  vec3 v = normalize(u_eye - v_pos);
  if (dot(n, v) < 0.0) n = -n;
  float nl = max(dot(n, l), 0.0);
  vec3 h = normalize(l + v);
  float spec = nl > 0.0 ? pow(max(dot(n, h), 0.0), u_shininess) : 0.0;
  vec3 c = 0.2 * base.rgb + nl * base.rgb + spec * u_specular + u_emissive;
  frag = vec4(min(c, vec3(1.0)), base.a);
}
)";

Status Compile(unsigned type, const char* src, unsigned* out) {
  unsigned s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  int ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(s, sizeof log - 1, nullptr, log);
    glDeleteShader(s);
    return UnsupportedError(std::string("GL: shader does not compile: ") + log);
  }
  *out = s;
  return Status::Ok();
}

void SetMat4(unsigned prog, const char* name, const Mat4& m) {
  float f[16];
  for (int i = 0; i < 16; ++i) f[i] = static_cast<float>(m[i]);
  glUniformMatrix4fv(glGetUniformLocation(prog, name), 1, GL_FALSE, f);
}

struct Shading {
  std::array<float, 4> diffuse{0.8f, 0.8f, 0.8f, 1};
  std::array<float, 3> specular{0, 0, 0}, emissive{0, 0, 0};
  float shininess = 32;
  bool lit = true;
  int texture = -1;
};

Shading ShadingOf(const scene::Scene& sc, int material) {
  Shading s;
  if (material < 0 || size_t(material) >= sc.materials.size()) return s;
  const scene::Material& m = sc.materials[material];
  s.diffuse = m.diffuse;
  if (m.transparency > 0 && m.model != scene::ShadingModel::kPbr) s.diffuse[3] = 1 - m.transparency;
  for (int i = 0; i < 3; ++i) s.emissive[i] = m.emissive[i];
  s.texture = m.diffuse_texture.texture;
  switch (m.model) {
    case scene::ShadingModel::kConstant:
    case scene::ShadingModel::kUnlit:
      s.lit = false;
      break;
    case scene::ShadingModel::kLambert:
      break;
    case scene::ShadingModel::kPbr: {
      const float metal = std::clamp(m.metallic, 0.0f, 1.0f);
      const float rough = std::clamp(m.roughness, 0.05f, 1.0f);
      for (int i = 0; i < 3; ++i) {
        s.specular[i] = 0.04f * (1 - metal) + m.diffuse[i] * metal;
        s.diffuse[i] = m.diffuse[i] * (1 - metal);
      }
      s.shininess = std::clamp(2.0f / (rough * rough * rough * rough) - 2.0f, 1.0f, 1024.0f);
      break;
    }
    default:
      for (int i = 0; i < 3; ++i) s.specular[i] = m.specular[i];
      s.shininess = m.shininess <= 1.0f ? std::max(1.0f, m.shininess * 128.0f) : m.shininess;
  }
  return s;
}

}  // namespace

Renderer::~Renderer() {
  for (GpuMesh& m : meshes_) {
    glDeleteVertexArrays(1, &m.vao);
    glDeleteBuffers(8, m.vbo);
    glDeleteBuffers(1, &m.ebo);
  }
  for (unsigned t : textures_) {
    if (t) glDeleteTextures(1, &t);
  }
  if (white_tex_) glDeleteTextures(1, &white_tex_);
  if (joint_tex_) glDeleteTextures(1, &joint_tex_);
  if (joint_tbo_) glDeleteBuffers(1, &joint_tbo_);
  if (program_) glDeleteProgram(program_);
}

StatusOr<std::unique_ptr<Renderer>> Renderer::Create(const scene::Scene& scene,
                                                     const RenderScene& rs) {
  std::unique_ptr<Renderer> r(new Renderer());
  P25_RETURN_IF_ERROR(r->Init(scene, rs));
  return r;
}

Status Renderer::Init(const scene::Scene& sc, const RenderScene& rs) {
  flip_v_ = !(sc.source_format == scene::SourceFormat::kGltf ||
              sc.source_format == scene::SourceFormat::kGlb);
  unsigned vs = 0, fs = 0;
  P25_RETURN_IF_ERROR(Compile(GL_VERTEX_SHADER, kVertexShader, &vs));
  Status st = Compile(GL_FRAGMENT_SHADER, kFragmentShader, &fs);
  if (!st.ok()) {
    glDeleteShader(vs);
    return st;
  }
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  int ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetProgramInfoLog(program_, sizeof log - 1, nullptr, log);
    return UnsupportedError(std::string("GL: shaders do not link: ") + log);
  }
  // Meshes.
  for (const MeshVertices& mv : rs.meshes) {
    GpuMesh g;
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(8, g.vbo);
    auto upload = [&](int loc, const void* data, size_t bytes, int comps, bool integer,
                      unsigned type) {
      glBindBuffer(GL_ARRAY_BUFFER, g.vbo[loc]);
      glBufferData(GL_ARRAY_BUFFER, bytes, data, GL_STATIC_DRAW);
      glEnableVertexAttribArray(loc);
      if (integer) {
        glVertexAttribIPointer(loc, comps, type, comps * (type == GL_UNSIGNED_SHORT ? 2 : 4) * 2,
                               nullptr);
      } else {
        glVertexAttribPointer(loc, comps, type, GL_FALSE, 0, nullptr);
      }
    };
    upload(0, mv.positions.data(), mv.positions.size() * 4, 3, false, GL_FLOAT);
    upload(1, mv.normals.data(), mv.normals.size() * 4, 3, false, GL_FLOAT);
    g.has_uv = !mv.texcoords.empty();
    if (g.has_uv)
      upload(2, mv.texcoords.data(), mv.texcoords.size() * 4, 2, false, GL_FLOAT);
    else
      glVertexAttrib2f(2, 0, 0);
    g.has_color = !mv.colors.empty();
    if (g.has_color) upload(3, mv.colors.data(), mv.colors.size() * 4, 4, false, GL_FLOAT);
    g.skinned = !mv.joints.empty();
    if (g.skinned) {
      // Two uvec4 slots over one interleaved uint16 array of kMaxInfluences per vertex.
      const GLsizei stride = kMaxInfluences * sizeof(uint16_t);
      glBindBuffer(GL_ARRAY_BUFFER, g.vbo[4]);
      glBufferData(GL_ARRAY_BUFFER, mv.joints.size() * 2, mv.joints.data(), GL_STATIC_DRAW);
      glEnableVertexAttribArray(4);
      glVertexAttribIPointer(4, 4, GL_UNSIGNED_SHORT, stride, nullptr);
      glEnableVertexAttribArray(5);
      glVertexAttribIPointer(5, 4, GL_UNSIGNED_SHORT, stride,
                             reinterpret_cast<const void*>(4 * sizeof(uint16_t)));
      const GLsizei wstride = kMaxInfluences * sizeof(float);
      glBindBuffer(GL_ARRAY_BUFFER, g.vbo[6]);
      glBufferData(GL_ARRAY_BUFFER, mv.weights.size() * 4, mv.weights.data(), GL_STATIC_DRAW);
      glEnableVertexAttribArray(6);
      glVertexAttribPointer(6, 4, GL_FLOAT, GL_FALSE, wstride, nullptr);
      glEnableVertexAttribArray(7);
      glVertexAttribPointer(7, 4, GL_FLOAT, GL_FALSE, wstride,
                            reinterpret_cast<const void*>(4 * sizeof(float)));
    }
    glGenBuffers(1, &g.ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, mv.indices.size() * 4, mv.indices.data(), GL_STATIC_DRAW);
    g.index_count = static_cast<int>(mv.indices.size());
    glBindVertexArray(0);
    meshes_.push_back(g);
  }
  // Textures actually used by a drawn material.
  textures_.assign(sc.textures.size(), 0);
  std::vector<bool> used(sc.textures.size(), false);
  for (const DrawItem& it : rs.items) {
    const Shading s = ShadingOf(sc, it.material);
    if (s.texture >= 0 && size_t(s.texture) < used.size()) used[s.texture] = true;
  }
  for (size_t t = 0; t < sc.textures.size(); ++t) {
    if (!used[t]) continue;
    const scene::Texture& tex = sc.textures[t];
    if (tex.bytes.empty() || tex.bytes.size() > (1u << 30)) {
      warnings_.push_back("texture '" + tex.id + "' has no image bytes; drawn untextured");
      continue;
    }
    int w = 0, h = 0, n = 0;
    stbi_uc* px =
        stbi_load_from_memory(tex.bytes.data(), static_cast<int>(tex.bytes.size()), &w, &h, &n, 4);
    if (!px) {
      warnings_.push_back("texture '" + tex.id + "' does not decode (" +
                          std::string(stbi_failure_reason() ? stbi_failure_reason() : "?") +
                          "); drawn untextured");
      continue;
    }
    unsigned id = 0;
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, px);
    stbi_image_free(px);
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    textures_[t] = id;
  }
  const uint8_t white[4] = {255, 255, 255, 255};
  glGenTextures(1, &white_tex_);
  glBindTexture(GL_TEXTURE_2D, white_tex_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glGenBuffers(1, &joint_tbo_);
  glBindBuffer(GL_TEXTURE_BUFFER, joint_tbo_);
  glBufferData(GL_TEXTURE_BUFFER, 64, nullptr, GL_DYNAMIC_DRAW);
  glGenTextures(1, &joint_tex_);
  glBindTexture(GL_TEXTURE_BUFFER, joint_tex_);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, joint_tbo_);
  GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    return UnsupportedError("GL: error " + std::to_string(err) + " while uploading the scene");
  }
  return Status::Ok();
}

void Renderer::Draw(const scene::Scene& sc, const RenderScene& rs, const Pose& pose,
                    const Camera& cam, int width, int height, const RenderOptions& opt) {
  const std::array<float, 4> bg =
      opt.silhouette ? std::array<float, 4>{0, 0, 0, 1} : opt.background;
  glClearColor(bg[0], bg[1], bg[2], bg[3]);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glUseProgram(program_);
  const double aspect = height > 0 ? double(width) / height : 1.0;
  SetMat4(program_, "u_view", ViewMatrix(cam));
  SetMat4(program_, "u_proj", ProjectionMatrix(cam, aspect));
  glUniform3f(glGetUniformLocation(program_, "u_eye"), float(cam.eye[0]), float(cam.eye[1]),
              float(cam.eye[2]));
  glUniform3f(glGetUniformLocation(program_, "u_view_dir"), float(cam.target[0] - cam.eye[0]),
              float(cam.target[1] - cam.eye[1]), float(cam.target[2] - cam.eye[2]));
  glUniform1i(glGetUniformLocation(program_, "u_silhouette"), opt.silhouette ? 1 : 0);
  glUniform1i(glGetUniformLocation(program_, "u_flip_v"), flip_v_ ? 1 : 0);
  glUniform1i(glGetUniformLocation(program_, "u_texture"), 0);
  glUniform1i(glGetUniformLocation(program_, "u_joints"), 1);
  const int loc_model = glGetUniformLocation(program_, "u_model");
  const int loc_skinned = glGetUniformLocation(program_, "u_skinned");
  const int loc_diffuse = glGetUniformLocation(program_, "u_diffuse");
  const int loc_specular = glGetUniformLocation(program_, "u_specular");
  const int loc_emissive = glGetUniformLocation(program_, "u_emissive");
  const int loc_shininess = glGetUniformLocation(program_, "u_shininess");
  const int loc_lit = glGetUniformLocation(program_, "u_lit");
  const int loc_textured = glGetUniformLocation(program_, "u_textured");
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_BUFFER, joint_tex_);
  int bound_skin = -1;
  std::vector<float> joint_data;
  for (const DrawItem& item : rs.items) {
    const GpuMesh& g = meshes_[item.mesh];
    if (item.skin >= 0 && g.skinned) {
      if (item.skin != bound_skin) {
        const std::vector<Mat4> jm = SkinMatrices(sc.skins[item.skin], pose);
        joint_data.resize(std::max<size_t>(jm.size(), 1) * 16);
        for (size_t j = 0; j < jm.size(); ++j) {
          for (int k = 0; k < 16; ++k) joint_data[j * 16 + k] = static_cast<float>(jm[j][k]);
        }
        glBindBuffer(GL_TEXTURE_BUFFER, joint_tbo_);
        glBufferData(GL_TEXTURE_BUFFER, joint_data.size() * 4, joint_data.data(), GL_DYNAMIC_DRAW);
        bound_skin = item.skin;
      }
      glUniform1i(loc_skinned, 1);
    } else {
      glUniform1i(loc_skinned, 0);
    }
    DrawItem rigid = item;
    if (!g.skinned) rigid.skin = -1;
    const Mat4 model = ItemMatrix(rs, rigid, pose);
    float mf[16];
    for (int k = 0; k < 16; ++k) mf[k] = static_cast<float>(model[k]);
    glUniformMatrix4fv(loc_model, 1, GL_FALSE, mf);
    const Shading s = ShadingOf(sc, item.material);
    glUniform4f(loc_diffuse, s.diffuse[0], s.diffuse[1], s.diffuse[2], s.diffuse[3]);
    glUniform3f(loc_specular, s.specular[0], s.specular[1], s.specular[2]);
    glUniform3f(loc_emissive, s.emissive[0], s.emissive[1], s.emissive[2]);
    glUniform1f(loc_shininess, s.shininess);
    glUniform1i(loc_lit, s.lit ? 1 : 0);
    const bool textured = g.has_uv && s.texture >= 0 && size_t(s.texture) < textures_.size() &&
                          textures_[s.texture] != 0;
    glUniform1i(loc_textured, textured ? 1 : 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, textured ? textures_[s.texture] : white_tex_);
    glActiveTexture(GL_TEXTURE1);
    glBindVertexArray(g.vao);
    if (!g.has_color) glVertexAttrib4f(3, 1, 1, 1, 1);
    glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
  glFinish();
}

}  // namespace p25::player
