// p25 player: draws a flattened scene (render_scene.h) with OpenGL 3.3 core (GLSL 330).
//
// Shading: one headlight (a white directional light along the view direction) plus ambient 0.2;
// Phong/Blinn/Lambert materials use diffuse, specular and shininess (X3D's 0..1 shininess is
// scaled by 128, COLLADA's exponent is used as is), constant/unlit ones their diffuse (plus
// emissive) colour, and metallic-roughness materials a Blinn-Phong approximation (diffuse =
// base * (1 - metallic), specular = mix(0.04, base, metallic), exponent 2 / roughness^4 - 2).
// The diffuse/base-colour texture (PNG or JPEG bytes of scene::Texture, decoded with stb_image)
// multiplies the diffuse colour, as do per-vertex colours. Faces are lit from both sides and never
// culled. glTF texture coordinates have their origin at the image's top left, the other formats'
// at its bottom left; both are honoured. Skinning is linear-blend on the GPU with up to
// kMaxInfluences influences per vertex and joint matrices in a texture buffer (RGBA32F, 4 texels
// a joint), so any skin up to kMaxJoints joints draws in one call.
// A silhouette mode draws every covered pixel white on black, unlit, for mask comparisons.
// A Renderer owns GL objects of the context that was current when it was made: use and destroy it
// with that context current.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "base/status.h"
#include "player/camera.h"
#include "player/pose.h"
#include "player/render_scene.h"
#include "scene/scene.h"

namespace p25::player {

struct RenderOptions {
  bool silhouette = false;
  std::array<float, 4> background{0.2f, 0.2f, 0.22f, 1.0f};
};

class Renderer {
 public:
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads `rs` (vertex buffers) and the scene's textures, compiles the shaders. kUnsupported if
  // GL reports a shader error. A texture that does not decode is drawn untextured, with a line
  // in warnings().
  static StatusOr<std::unique_ptr<Renderer>> Create(const scene::Scene& scene,
                                                    const RenderScene& rs);

  // Draws one frame into the bound framebuffer of size width x height.
  void Draw(const scene::Scene& scene, const RenderScene& rs, const Pose& pose, const Camera& cam,
            int width, int height, const RenderOptions& options);

  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  Renderer() = default;
  struct GpuMesh {
    unsigned vao = 0, vbo[8] = {0, 0, 0, 0, 0, 0, 0, 0}, ebo = 0;
    int index_count = 0;
    bool has_uv = false, has_color = false, skinned = false;
  };
  Status Init(const scene::Scene& scene, const RenderScene& rs);
  unsigned program_ = 0;
  unsigned joint_tbo_ = 0, joint_tex_ = 0;
  unsigned white_tex_ = 0;
  std::vector<GpuMesh> meshes_;
  std::vector<unsigned> textures_;  // per scene texture, 0 when it did not decode
  std::vector<std::string> warnings_;
  bool flip_v_ = true;
};

}  // namespace p25::player
