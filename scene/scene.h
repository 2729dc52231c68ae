// p25 scene model: the one in-memory representation every module shares.
//
// Readers (parsers/) fill it, writers (parsers/) and the stream split (scene/stream_split.h) read
// it, the codec/BBA/MP4 layers move its heavy arrays into elementary streams and back, and the
// player renders it. Design rules:
//  * Keep what the file said: transforms stay as the file gave them (a list of ops), instancing
//    stays instancing (a node may be the child of several parents), polygons stay polygons,
//    per-corner attributes keep their own index arrays, texture bytes are kept byte for byte.
//  * What a reader cannot model is kept as an Extra (the element's source text, tagged with its
//    format) on the node or scene it belongs to, so the same format's writer puts it back.
//  * Everything is plain data with value semantics (vectors of structs, indices as links), so a
//    scene can be copied, compared (scene/compare.h) and split without pointer fix-ups.
// Indices: every cross reference is an int index into the owning Scene vector; -1 means none.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace p25::scene {

using Mat4 = std::array<double, 16>;  // column-major (OpenGL/glTF order), m[col*4+row]
Mat4 IdentityMat4();

enum class SourceFormat { kUnknown, kCollada, kX3d, kXmt, kGltf, kGlb, kObj, kPly, kOff, kMp4 };
const char* SourceFormatName(SourceFormat f);

// An element the model does not represent, kept verbatim for the writer of the same format.
// `text` is the serialized element (XML for COLLADA/X3D/XMT, JSON for glTF).
struct Extra {
  SourceFormat format = SourceFormat::kUnknown;
  std::string tag;   // element name or JSON key ("light", "Viewpoint", "extensions")
  std::string text;  // the element's full source text
  int position = -1;  // for XML: index among the parent's children where it appeared (-1: end)
};

// ---------------------------------------------------------------------------------------------
// Transforms

enum class TransformKind {
  kMatrix,     // values[0..15], column-major
  kTranslate,  // values[0..2]
  kRotate,     // axis values[0..2], angle values[3] in degrees (COLLADA) -- see angle_in_radians
  kScale,      // values[0..2]
  kLookAt,     // eye[0..2], interest[3..5], up[6..8] (COLLADA lookat)
  kSkew,       // angle deg values[0], rotation axis [1..3], translation axis [4..6] (COLLADA skew)
  kQuaternion, // x,y,z,w values[0..3] (glTF rotation)
  kX3dTransform,  // translation[0..2] rotation axis[3..5] angle(rad)[6] scale[7..9]
                  // scaleOrientation axis[10..12] angle(rad)[13] center[14..16]
};

struct TransformOp {
  TransformKind kind = TransformKind::kMatrix;
  std::string sid;  // COLLADA sid, so animations can target it
  std::vector<double> values;
};

// Composes `ops` left to right (parent-most first) into one matrix.
Mat4 ComposeTransform(const std::vector<TransformOp>& ops);

// a * b (column-major, a applied after b).
Mat4 MulMat4(const Mat4& a, const Mat4& b);
// Inverse of an affine matrix (3x3 part and translation; the last row is taken as 0 0 0 1).
// False, and *out the identity, when the 3x3 part is singular or not finite.
bool InvertAffine(const Mat4& m, Mat4* out);

// ---------------------------------------------------------------------------------------------
// Geometry

enum class AttributeSemantic {
  kPosition,
  kNormal,
  kTexCoord,
  kColor,
  kTangent,
  kJointIndices,  // int attribute
  kJointWeights,
  kGeneric,
};
const char* AttributeSemanticName(AttributeSemantic s);

// How an attribute's values map onto the mesh.
enum class AttributeBinding {
  kPerVertex,  // value i belongs to position i (indexed through Mesh::corner_indices)
  kPerCorner,  // one value per face corner: through `indices` if present, else in corner order
  kPerFace,    // one value per face: through `indices` if present, else in face order
};

struct Attribute {
  AttributeSemantic semantic = AttributeSemantic::kGeneric;
  std::string name;  // source id / DEF / glTF semantic ("TEXCOORD_1"), kept for writers
  int set = 0;       // texture-coordinate or color set number
  int components = 3;
  bool is_int = false;
  std::vector<float> floats;   // components * count, when !is_int
  std::vector<int32_t> ints;   // components * count, when is_int
  AttributeBinding binding = AttributeBinding::kPerVertex;
  std::vector<int32_t> indices;  // see AttributeBinding; empty = direct

  size_t count() const {
    size_t n = is_int ? ints.size() : floats.size();
    return components > 0 ? n / static_cast<size_t>(components) : 0;
  }
};

enum class PrimitiveKind { kPolygons, kLines, kPoints };

// One primitive group: faces of any size sharing one material.
// Positions are attributes[position_attribute()] and face corners index them.
struct Mesh {
  std::string id, name;
  PrimitiveKind kind = PrimitiveKind::kPolygons;
  std::string source_primitive;  // what the file used ("triangles", "polylist", "tristrips",
                                 // "IndexedFaceSet", "TriangleSet"...) for writers that care
  std::vector<uint32_t> face_sizes;     // corners per face (2 for lines, 1 for points)
  std::vector<int32_t> corner_indices;  // position index per corner, sum(face_sizes) entries
  // Polygons with holes (COLLADA <ph>): hole loops per face, kept for writers; the face itself is
  // the outer loop.
  std::vector<std::vector<std::vector<int32_t>>> holes;
  std::vector<Attribute> attributes;
  std::string material_symbol;  // COLLADA material symbol / X3D appearance / glTF material
  int material = -1;            // resolved default material (index into Scene::materials)
  bool ccw = true, solid = true, convex = true;
  float crease_angle = 0.0f;  // radians (X3D creaseAngle)
  int stream = -1;  // >= 0: arrays moved into stream-split payload #stream (scene/stream_split.h)
  // Reference to the elementary stream that carries the arrays, as the scene description names
  // it ("od:3" in an MP4's scene description); empty for inline arrays. Readers set it from the
  // format's binding convention (docs/binding.md), writers write it instead of the arrays.
  std::string stream_url;

  // Index of the first attribute with `semantic` and `set`, or -1.
  int FindAttribute(AttributeSemantic semantic, int set = 0) const;
  int position_attribute() const { return FindAttribute(AttributeSemantic::kPosition); }
  size_t vertex_count() const;
  // Number of triangles after fan triangulation of each polygon (lines/points: 0).
  size_t TriangleCount() const;
};

// A reusable geometry: a COLLADA <geometry>, a glTF mesh, an X3D geometry node.
struct Geometry {
  std::string id, name;
  std::vector<Mesh> primitives;
  std::vector<float> morph_weights;  // glTF default morph weights
  std::vector<Extra> extras;
};

// ---------------------------------------------------------------------------------------------
// Appearance

struct Texture {
  std::string id, name;
  std::string uri;        // as written in the file (relative), empty when embedded only
  std::string mime_type;  // "image/png", "image/jpeg", or "" when unknown
  std::vector<uint8_t> bytes;  // the image file's bytes, unchanged; empty if it could not be read
  bool embedded = false;  // bytes came from inside the scene file (data URI, glb buffer, zae)
  int stream = -1;        // >= 0: bytes moved into stream-split payload
  std::string stream_url;  // "od:N" when the image travels in its own stream (see Mesh)
  std::vector<Extra> extras;
};

struct TextureRef {
  int texture = -1;  // index into Scene::textures
  int texcoord_set = 0;
  std::string texcoord_name;  // COLLADA texcoord semantic ("UVSET0", "CHANNEL1")
  float scale = 1.0f;         // normal scale / occlusion strength
};

enum class ShadingModel { kPhong, kBlinn, kLambert, kConstant, kPbr, kUnlit };

struct Material {
  std::string id, name;
  ShadingModel model = ShadingModel::kPhong;
  std::array<float, 4> diffuse{0.8f, 0.8f, 0.8f, 1.0f};  // also PBR base colour factor
  std::array<float, 4> specular{0, 0, 0, 1};
  std::array<float, 4> emissive{0, 0, 0, 1};
  std::array<float, 4> ambient{0, 0, 0, 1};
  float shininess = 0.2f;      // X3D 0..1 convention; COLLADA stores its own value as-is
  float transparency = 0.0f;   // 0 opaque
  float metallic = 1.0f, roughness = 1.0f;  // glTF defaults
  TextureRef diffuse_texture, normal_texture, emissive_texture, metallic_roughness_texture,
      occlusion_texture, specular_texture;
  bool double_sided = false;
  std::string alpha_mode;  // glTF "OPAQUE" / "MASK" / "BLEND" ("" = default)
  float alpha_cutoff = 0.5f;
  std::vector<Extra> extras;
};

// ---------------------------------------------------------------------------------------------
// Skins and animation

// Per-vertex influences in compressed-row form: vertex v has influence_counts[v] pairs starting at
// the running sum of counts. Vertex numbering is that of the skinned mesh's positions.
struct Skin {
  std::string id, name;
  int geometry = -1;                 // the skinned geometry (index into Scene::geometries)
  std::vector<int> joints;           // node indices, in the skin's joint order
  std::vector<std::string> joint_names;  // names/sids as the file listed them
  std::vector<Mat4> inverse_bind_matrices;  // one per joint (empty: identity)
  Mat4 bind_shape_matrix = IdentityMat4();
  int skeleton_root = -1;            // node index (glTF skeleton / COLLADA <skeleton>)
  std::vector<uint32_t> influence_counts;
  std::vector<int32_t> influence_joints;  // indices into `joints`
  std::vector<float> influence_weights;
  int stream = -1;
  // "od:N": the influences travel in the sample of that mesh stream (MPEG-4 Part 25 files,
  // docs/binding.md); the influence arrays are then empty until the stream is decoded.
  std::string stream_url;
  std::vector<Extra> extras;
};

enum class Interpolation { kLinear, kStep, kCubicSpline, kBezier, kHermite };
const char* InterpolationName(Interpolation i);

struct AnimationSampler {
  std::vector<float> input;   // key times, seconds
  std::vector<float> output;  // output_components values per key
  int output_components = 1;
  Interpolation interpolation = Interpolation::kLinear;
  // Per-key interpolation when it varies (COLLADA INTERPOLATION source); empty = uniform.
  std::vector<Interpolation> per_key_interpolation;
  std::vector<float> in_tangents, out_tangents;  // COLLADA bezier/hermite (2 per component)
};

struct AnimationChannel {
  int sampler = -1;
  int target_node = -1;
  // What is animated: glTF "translation"/"rotation"/"scale"/"weights"; COLLADA the target path
  // after the node id ("rotateX.ANGLE", "transform", "translate.X"); X3D the field name.
  std::string target_path;
  int target_transform = -1;  // index into the node's transform ops when path names one
};

struct Animation {
  std::string id, name;
  std::vector<AnimationSampler> samplers;
  std::vector<AnimationChannel> channels;
  int stream = -1;
  // "od:N" when the animation travels in a BBA stream of an MPEG-4 Part 25 file (docs/binding.md):
  // samplers and channels are then empty until the decoder fills them from the stream.
  std::string stream_url;
  std::vector<Extra> extras;
};

// ---------------------------------------------------------------------------------------------
// Nodes

enum class NodeKind {
  kGroup,     // plain grouping/transform node
  kJoint,     // COLLADA JOINT / glTF skin joint / HAnimJoint
  kSegment,   // HAnimSegment
  kSite,      // HAnimSite
  kHumanoid,  // HAnimHumanoid
  kInline,    // X3D Inline (url kept, never fetched by the reader)
};

// A geometry placed under a node, with the materials bound to its primitives.
struct MaterialBinding {
  std::string symbol;  // COLLADA bind_material symbol, "" for formats without symbols
  int material = -1;
};

struct GeometryInstance {
  int geometry = -1;
  int skin = -1;  // index into Scene::skins when the instance is skinned (instance_controller)
  std::string controller_id;  // COLLADA controller id when instanced through one
  std::vector<MaterialBinding> materials;
  std::string def_name;  // X3D DEF of the Shape ("" if none)
  bool is_use = false;   // X3D: this Shape was a USE of an earlier DEF
};

// A child link. The same node may be linked from several parents (instancing).
struct ChildRef {
  int node = -1;
  bool is_instance = false;  // COLLADA instance_node / X3D USE: a reference, not the definition
};

struct Node {
  std::string id, name, sid;  // COLLADA id/name/sid; X3D DEF in id; glTF name
  NodeKind kind = NodeKind::kGroup;
  std::vector<TransformOp> transforms;
  std::vector<ChildRef> children;
  std::vector<GeometryInstance> geometries;
  std::vector<std::string> urls;  // X3D Inline url list
  // MPEG-4 BBA boneID of a joint (XMT-A SBBone), -1 when the file gave none. The p25 XMT-A
  // writer numbers joints in the order of their BBA stream (docs/binding.md); the decoder maps
  // a stream's joint j onto the joint node with bone_id j.
  int bone_id = -1;
  std::vector<Extra> extras;  // cameras, lights, viewpoints, metadata, unknown children
  bool in_library = false;    // COLLADA library_nodes: defined outside the visual scene tree
};

// ---------------------------------------------------------------------------------------------

struct Asset {
  std::string generator, version, copyright, title;
  // ISO 8601 dates as the source gave them (COLLADA <created>/<modified>); empty when absent.
  std::string created, modified;
  double unit_meter = 1.0;
  std::string unit_name;
  std::string up_axis;  // "Y_UP", "Z_UP", "X_UP" or ""
};

struct Scene {
  SourceFormat source_format = SourceFormat::kUnknown;
  std::string source_path;
  Asset asset;
  std::vector<Node> nodes;
  std::vector<int> roots;  // top-level nodes of the (default) scene, in order
  std::vector<Geometry> geometries;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Skin> skins;
  std::vector<Animation> animations;
  std::vector<Extra> extras;  // scene-level elements the model does not represent

  // Total number of primitives (meshes) over all geometries.
  size_t MeshCount() const;
};

// The rotation that takes a scene of Asset::up_axis `up_axis` to Y up: Z_UP (x, y, z) ->
// (x, z, -y), X_UP (x, y, z) -> (-y, x, z), anything else the identity.
Mat4 UpAxisToYUp(const std::string& up_axis);

// `scene` for a writer of a Y-up format (X3D, XMT-A, glTF): itself when its up axis is Y, none
// or unknown; else a copy in *storage whose roots hang under one new root node (appended, so
// every other index stays valid) carrying UpAxisToYUp as a matrix, with up_axis "Y_UP".
const Scene& AsYUp(const Scene& scene, Scene* storage);

// Every node's world matrix with no animation applied (its transform ops), along its first path
// from Scene::roots depth first; nodes no root reaches (library nodes) are treated as roots.
// Iterative, each node visited once: safe on cyclic or deep links (out-of-range children are
// ignored).
std::vector<Mat4> RestWorldMatrices(const Scene& scene);

// The walk RestWorldMatrices makes, with what it finds on the way: per node its parent on its
// first path (-1 for a root, and for a node no root reaches that starts a walk of its own),
// whether a root reaches it, its rest world matrix (RestWorldMatrices), and how many links name
// it (Scene::roots entries plus child links: more than one means instanced or shared).
struct NodePaths {
  std::vector<int> parent;
  std::vector<bool> reached;
  std::vector<Mat4> world;
  std::vector<int> links;
};
NodePaths FirstPaths(const Scene& scene);

// What a reader did not take into the model: one line per skipped or kept-opaque element, with
// the file and line ("duck.dae:120: <light> kept as extra").
struct ReadReport {
  std::vector<std::string> skipped;  // dropped entirely (e.g. unsupported, with reason)
  std::vector<std::string> kept;     // kept as Extra, written back by the same format
  std::vector<std::string> warnings; // accepted with a repair (e.g. triangulated, clamped)
};

}  // namespace p25::scene
