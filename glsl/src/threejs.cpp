// The three.js target (oss/threejs.h): wraps the generator's node functions
// in a THREE.ShaderMaterial lit by three.js's own lights.
//
// Why ShaderMaterial and not RawShaderMaterial or MeshStandardMaterial with
// onBeforeCompile: ShaderMaterial gets three.js's built-in attributes and
// matrices and resolves its shader chunks (#include <lights_fragment_begin>),
// so the material runs three.js's own light loop, with each light's distance
// and spot falloff and its shadow map exactly as three.js's materials do, and
// its own tone mapping and output colour space; a RawShaderMaterial would
// have to declare all of that by hand, and onBeforeCompile patches
// MeshStandardMaterial's source text, which changes between three.js
// releases and carries a GGX lobe that the models do not have.
//
// How the lights reach the model: three.js calls RE_Direct(directLight, ...)
// once per direct light (lights_fragment_begin's loops, unrolled to the
// scene's NUM_POINT_LIGHTS, NUM_SPOT_LIGHTS and NUM_DIR_LIGHTS), with
// directLight.color the irradiance that light gives a surface facing it
// (colour x intensity x falloff x spot mask x shadow) and
// directLight.direction the unit vector toward it. Each call is one call of
// the model's per-light entry node_oss_<model>_light(point, L, E, radiance)
// (the same function that the GLSL targets' light loops call after
// scene_light.glsl has evaluated a light), on the shading point that
// node_oss_<model>_lit_point computed once before three.js's loop (RE_Direct
// is a macro, so the point stays a local of main()): the
// model's radiance_lit form, summed over three.js's lights as it goes, with
// no light arrays in between. At most OSS_MAX_LIGHTS (the export's --lights
// N) lights are taken, three.js's order; the rest are dropped. The library's
// own loop node_oss_<model>_lit is not called; its light arrays are plain
// globals here (OSS_LIGHT_UNIFORMS, defined first, keeps the library from
// declaring them as uniforms), and oss_light_count counts three.js's lights
// where the scene has more than N (OSS_THREE_CAP; otherwise nothing is
// counted: a branch per light costs SwiftShader both of its sides).
//
// The ambient lights (AmbientLight, HemisphereLight, LightProbe) reach the
// model through RE_IndirectDiffuse: one call of its ambient entry
// node_oss_<model>_ambient(point, E_front, E_back, radiance) (core
// radiance_ambient) into reflectedLight.indirectDiffuse (kAmbient). The exact
// mode reads the key light only.
#include "oss/threejs.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace oss::glsl {
namespace {

std::string number(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::string js_array(const Vec3& v) { return "[" + number(v.x) + ", " + number(v.y) + ", " + number(v.z) + "]"; }

// A JS string literal (double quotes), for material names.
std::string js_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\')
      out += '\\', out += static_cast<char>(c);
    else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else
      out += static_cast<char>(c);  // UTF-8 passes through
  }
  return out + "\"";
}

// GLSL text inside a JS template literal: `, \ and ${ escaped (the
// generator's comments are printable ASCII without backslashes, but the
// module must not depend on it).
std::string js_template(const std::string& glsl) {
  std::string out;
  for (std::size_t i = 0; i < glsl.size(); ++i) {
    const char c = glsl[i];
    if (c == '`' || c == '\\')
      out += '\\';
    else if (c == '$' && i + 1 < glsl.size() && glsl[i + 1] == '{')
      out += '\\';
    out += c;
  }
  return out;
}

// The snippet's text without the lines that three.js writes itself
// (#version, a precision statement).
std::string strip_preamble(const std::string& text) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("#version", 0) == 0 || line.rfind("precision ", 0) == 0) continue;
    out << line << '\n';
  }
  return out.str();
}

const char* kVertex = R"(// three.js's standard vertex chunks (as MeshLambertMaterial's), so skinning,
// morph targets, batching, clipping and shadow maps work as for its own materials.
varying vec3 vViewPosition;
#include <common>
#include <batching_pars_vertex>
#include <normal_pars_vertex>
#include <morphtarget_pars_vertex>
#include <skinning_pars_vertex>
#include <shadowmap_pars_vertex>
#include <logdepthbuf_pars_vertex>
#include <clipping_planes_pars_vertex>
#ifndef USE_TANGENT
attribute vec4 tangent;  // a geometry without tangents reads (0, 0, 0, 1): the model builds a frame around N
#endif
varying vec3 vOssTangent;  // view space
#ifdef OSS_THICKNESS
// The thickness bake, scene units, under either name: a_thickness (the GLSL
// targets' name) or _thickness (GLTFLoader's name for a glTF's _THICKNESS,
// the add-on's export). An absent one reads 0: give a mesh one of them;
// neither: 0, the paper's form.
attribute float a_thickness;
attribute float _thickness;
varying float vOssThickness;
#ifdef OSS_THICKNESS_MAP
// createMaterial({ thicknessMap }) or ({ thicknessFrom }): the thickness from the
// map's G channel over uv (KHR_materials_volume's thickness texture, in the mesh's
// space), times the model matrix's scale, here in vOssThickness.
varying vec2 vOssUv;
#endif
#endif
void main() {
  #include <morphinstance_vertex>
  #include <batching_vertex>
  #include <beginnormal_vertex>
  #include <morphnormal_vertex>
  #include <skinbase_vertex>
  #include <skinnormal_vertex>
  #include <defaultnormal_vertex>
  #include <normal_vertex>
  #include <begin_vertex>
  #include <morphtarget_vertex>
  #include <skinning_vertex>
  #include <project_vertex>
  #include <logdepthbuf_vertex>
  #include <clipping_planes_vertex>
  vViewPosition = - mvPosition.xyz;
  vOssTangent = ( modelViewMatrix * vec4( tangent.xyz, 0.0 ) ).xyz;
#ifdef OSS_THICKNESS
#ifdef OSS_THICKNESS_MAP
  vOssUv = uv;
  vOssThickness = pow( abs( determinant( mat3( modelMatrix ) ) ), 1.0 / 3.0 );
#else
  vOssThickness = a_thickness + _thickness;
#endif
#endif
  #include <worldpos_vertex>
  #include <shadowmap_vertex>
}
)";

// The fragment shader's three.js part before main(): its chunks and varyings.
const char* kFragmentPars = R"(#include <common>
#include <lights_pars_begin>
#include <normal_pars_fragment>
#include <shadowmap_pars_fragment>
#include <logdepthbuf_pars_fragment>
#include <clipping_planes_pars_fragment>
varying vec3 vViewPosition;
varying vec3 vOssTangent;
#ifdef OSS_THICKNESS
varying float vOssThickness;
#ifdef OSS_THICKNESS_MAP
varying vec2 vOssUv;
uniform sampler2D oss_thickness_map;  // G: thickness / oss_thickness_factor, the mesh's space
uniform float oss_thickness_factor;
#endif
#endif
#ifdef OSS_THREE_INPUTS
// The parity test (tests/web): the shading point from float textures at
// gl_FragCoord instead of the rasterised geometry; view space, thickness in w.
uniform highp sampler2D oss_input_position;
uniform highp sampler2D oss_input_normal;
uniform highp sampler2D oss_input_tangent;
#endif
)";

// main() up to the lighting: the shading point, from the geometry or (the
// parity test) from the input textures.
const char* kFragmentBegin = R"(void main() {
  #include <clipping_planes_fragment>
  vec4 diffuseColor = vec4( 1.0 );
  ReflectedLight reflectedLight = ReflectedLight( vec3( 0.0 ), vec3( 0.0 ), vec3( 0.0 ), vec3( 0.0 ) );
  #include <logdepthbuf_fragment>
#ifdef OSS_THREE_INPUTS
  ivec2 oss_texel = ivec2( gl_FragCoord.xy );
  vec4 oss_in_position = texelFetch( oss_input_position, oss_texel, 0 );
  vec3 normal = texelFetch( oss_input_normal, oss_texel, 0 ).xyz;
  vec3 oss_tangent = texelFetch( oss_input_tangent, oss_texel, 0 ).xyz;
  float oss_thickness = oss_in_position.w;
  #define vViewPosition ( - oss_in_position.xyz )
#else
  #include <normal_fragment_begin>
  vec3 oss_tangent = vOssTangent;
#if defined( OSS_THICKNESS ) && defined( OSS_THICKNESS_MAP )
  float oss_thickness = texture( oss_thickness_map, vOssUv ).g * oss_thickness_factor * vOssThickness;
#elif defined( OSS_THICKNESS )
  float oss_thickness = vOssThickness;
#else
  float oss_thickness = 0.0;
#endif
#endif
)";

// After the lighting: three.js's output chunks (tone mapping and output colour
// space apply on screen, not in a linear render target).
const char* kFragmentEnd = R"(  vec3 outgoingLight = reflectedLight.directDiffuse + reflectedLight.indirectDiffuse;
  #include <opaque_fragment>
  #include <tonemapping_fragment>
  #include <colorspace_fragment>
  #include <premultiplied_alpha_fragment>
}
)";

// Scene-lit: three.js's ambient lights. lights_fragment_begin sums the
// irradiance of the AmbientLights (ambientLightColor: colour x intensity),
// the LightProbes (shGetIrradianceAt, SH irradiance) and the HemisphereLights
// at geometryNormal into `irradiance`, and lights_fragment_end passes it to
// RE_IndirectDiffuse once. It is irradiance on the surface, the quantity a
// direct light's colour x NoL is: MeshLambertMaterial adds irradiance x
// diffuse / pi (BRDF_Lambert), so a uniform sky of radiance L is an
// AmbientLight of intensity pi L. That is E_front of the model's ambient
// entry node_oss_<model>_ambient(point, E_front, E_back, radiance) (core
// radiance_ambient); E_back is the same lights' irradiance from the
// hemisphere around -N, which lights the far side through the body. (Light
// probe grids reach E_front through three.js's irradiance but not E_back.)
const char* kAmbient = R"(// The irradiance of three.js's ambient, probe and hemisphere lights from the
// hemisphere around -N (lights_fragment_begin's irradiance at -N).
vec3 oss_three_irradiance_back( const in vec3 N ) {
  vec3 E = getAmbientLightIrradiance( ambientLightColor );
#if defined( USE_LIGHT_PROBES )
  E += getLightProbeIrradiance( lightProbe, - N );
#endif
#if ( NUM_HEMI_LIGHTS > 0 )
  #pragma unroll_loop_start
  for ( int i = 0; i < NUM_HEMI_LIGHTS; i ++ ) {
    E += getHemisphereLightIrradiance( hemisphereLights[ i ], - N );
  }
  #pragma unroll_loop_end
#endif
  return E;
}
// three.js's ambient lights (lights_fragment_end calls it once, in main()): the
// model's ambient entry, E_front three.js's irradiance at N, E_back the above.
)";

struct Uniform {
  std::string glsl_name;  // oss_<name>
  std::string name;       // the input's name
  int components;
  Vec3 value;
  bool derived;
};

}  // namespace

std::string threejs_module(const Options& options) {
  if (options.target != Target::gles300)
    throw std::invalid_argument("the three.js target is GLSL ES 3.00 (WebGL 2): target must be gles300");
  if (options.snippet)
    throw std::invalid_argument("--snippet does not apply to the three.js target (it writes a whole material)");
  if (options.ocio)
    throw std::invalid_argument(
        "--ocio-view does not apply to the three.js target: three.js applies its renderer's "
        "tone mapping and output colour space");
  const bool scene = options.lights > 0;
  const Lighting lighting = scene ? Lighting::scene : Lighting::exact;
  const bool thickness = options.thickness && reads_thickness(options.model, lighting);
  const bool directional = !scene && options.light == LightType::directional;

  Options snip = options;
  snip.snippet = true;
  // Scene-lit: light arrays of N, gathered from three.js's RE_Direct calls.
  const Shader shader = generate(snip);
  const std::string id = options.name.empty() ? "" : sanitize_identifier(options.name);
  // The exact OSS with a thickness: node_oss_oss_thickness[_<id>] (README
  // "Exporting GLSL for an engine", --snippet), beside the snippet's node_oss_oss.
  const std::string node = !scene && thickness ? "node_oss_" + std::string(model_name(options.model)) + "_thickness" +
                                                     (id.empty() ? "" : "_" + id)
                                               : shader.node_function;
  // Scene-lit: the per-point and per-light entries (scene_light.glsl, OssLitPoint).
  const std::string suffix = id.empty() ? "" : "_" + id;
  const std::string point_node = "node_oss_" + std::string(model_name(options.model)) + "_lit_point" + suffix;
  const std::string light_node = "node_oss_" + std::string(model_name(options.model)) + "_light" + suffix;
  const std::string ambient_node = "node_oss_" + std::string(model_name(options.model)) + "_ambient" + suffix;
  std::vector<Uniform> uniforms;
  if (options.uniforms)
    for (const auto& in : shader_inputs(options.model, options.material, options.isotropic, lighting))
      uniforms.push_back({input_identifier(id, in.name), in.name, in.components, in.value, in.derived});

  // The fragment shader.
  std::ostringstream f;
  f << "// OSS Material, model " << model_name(options.model) << ", "
    << (scene ? "scene-lit: each of three.js's direct lights through the model's radiance_lit form, its ambient "
                "lights through radiance_ambient"
        : directional ? "the exact mode: the scene's first DirectionalLight as the key light"
                      : "the exact mode: the scene's first PointLight as the key light")
    << ".\n";
  if (thickness) f << "#define OSS_THICKNESS\n";
  if (scene) {
    const std::string n = "[" + std::to_string(options.lights) + "]";
    f << "#define OSS_LIGHT_UNIFORMS  // no light uniforms: three.js's RE_Direct calls the per-light entry\n"
         "int oss_light_count;  // three.js's lights taken so far (RE_Direct, where the scene has more than "
         "OSS_MAX_LIGHTS)\n"
         "// Read only by the library's own light loop node_oss_<model>_lit, which is not called here.\n"
         "int oss_light_type"
      << n
      << ";\n"
         "highp vec3 oss_light_position"
      << n
      << ";\n"
         "highp vec3 oss_light_direction"
      << n
      << ";\n"
         "vec3 oss_light_color"
      << n
      << ";\n"
         "float oss_light_power"
      << n
      << ";\n"
         "highp vec2 oss_light_spot"
      << n
      << ";\n"
         "float oss_light_shadow"
      << n << ";\n";
  }
  f << strip_preamble(shader.fragment);
  f << "#line 1 100  // three.js\n" << kFragmentPars;
  if (scene) {
    // three.js writes its light counts into the shader text (NUM_POINT_LIGHTS ... are
    // numbers by then): the count and cap are compiled in only where the scene has more
    // direct lights than the export takes.
    f << "#if NUM_POINT_LIGHTS + NUM_SPOT_LIGHTS + NUM_SUN_LIGHTS + NUM_DIR_LIGHTS > OSS_MAX_LIGHTS\n"
         "#define OSS_THREE_CAP  // more of three.js's direct lights than --lights: the rest are dropped\n"
         "#endif\n"
         "#ifdef OSS_LIGHT_E_MAX\n"
         "#define OSS_THREE_E( E ) min( E, vec3( OSS_LIGHT_E_MAX ) )  // mediump: below fp16's 65504, as "
         "scene_light.glsl\n"
         "#else\n"
         "#define OSS_THREE_E( E ) ( E )\n"
         "#endif\n"
         "// One of three.js's direct lights (lights_fragment_begin calls it once per light, in\n"
         "// main(), where oss_point is the shading point): the model's per-light entry with\n"
         "// three.js's direction and irradiance. A macro, not a function: the point stays\n"
         "// main()'s local (through a global, SwiftShader was slower per light).\n"
         "#ifdef OSS_THREE_CAP\n"
         "#define RE_Direct( directLight, geometryPosition, geometryNormal, geometryViewDir, geometryClearcoatNormal, "
         "material, reflectedLight ) "
         "  if ( oss_light_count < OSS_MAX_LIGHTS ) { "
         "    oss_light_count += 1; "
         "    "
      << light_node
      << "( oss_point, directLight.direction, OSS_THREE_E( directLight.color ), reflectedLight.directDiffuse ); "
         "  }\n"
         "#else\n"
         "#define RE_Direct( directLight, geometryPosition, geometryNormal, geometryViewDir, geometryClearcoatNormal, "
         "material, reflectedLight ) "
         "  "
      << light_node
      << "( oss_point, directLight.direction, OSS_THREE_E( directLight.color ), reflectedLight.directDiffuse )\n"
         "#endif\n"
      << kAmbient << "#define RE_IndirectDiffuse( irradiance, geometryPosition, geometryNormal, geometryViewDir, "
      << "geometryClearcoatNormal, material, reflectedLight ) " << ambient_node
      << "( oss_point, OSS_THREE_E( irradiance ), OSS_THREE_E( oss_three_irradiance_back( geometryNormal ) ), "
         "reflectedLight.indirectDiffuse )\n";
  } else {
    f << "uniform float oss_light_L;  // the paper's light intensity L of the key light\n";
    if (directional)
      f << "uniform float oss_light_distance;  // the distance the model's 1/dL terms use, scene units\n";
  }
  f << kFragmentBegin;
  if (scene) {
    // The shading point as lights_fragment_begin's geometryPosition, geometryNormal
    // and geometryViewDir, which it declares only inside the chunk.
    f << "  oss_light_count = 0;\n"
         "  OssLitPoint oss_point;\n"
         "  "
      << point_node
      << "( - vViewPosition, normal, oss_tangent, isOrthographic ? vec3( 0.0, 0.0, 1.0 ) : normalize( vViewPosition "
         "),\n"
         "    oss_thickness, oss_point );\n"
         "  int material = 0;  // RE_Direct's material argument, unused\n"
         "  #include <lights_fragment_begin>  // RE_Direct adds each light to reflectedLight.directDiffuse\n"
         "  #include <lights_fragment_end>  // RE_IndirectDiffuse adds the ambient light to "
         "reflectedLight.indirectDiffuse\n";
  } else {
    // The key light, in view space as three.js's light uniforms are.
    const char* count = directional ? "NUM_DIR_LIGHTS" : "NUM_POINT_LIGHTS";
    f << "  vec3 oss_P = - vViewPosition;\n"
         "  vec3 oss_V = isOrthographic ? vec3( 0.0, 0.0, 1.0 ) : vViewPosition;\n"
         "  vec3 radiance = vec3( 0.0 );\n"
         "#if "
      << count << " > 0\n  " << node << "( oss_P, normal, oss_tangent, oss_V, " << (thickness ? "oss_thickness, " : "")
      << (directional ? "directionalLights[ 0 ].direction, oss_light_distance, directionalLights[ 0 ].color"
                      : "pointLights[ 0 ].position, pointLights[ 0 ].color")
      << ", oss_light_L, radiance );\n#endif\n"
         "  reflectedLight.directDiffuse = radiance;\n";
  }
  f << kFragmentEnd;

  // The module.
  const std::string model = std::string(model_name(options.model));
  const Mode mode = scene ? Mode::scene : Mode::exact;
  std::ostringstream m;
  m << "// Generated by oss-glsl (OSS Material): a three.js " << kThreejsVersion << " material, model " << model << ", "
    << (scene ? "scene-lit" : "exact mode") << ", " << precision_name(options.precision) << ", "
    << (options.uniforms ? "uniforms" : "baked") << ".\n"
    << "// Models: Lee, Kim, Chin 2014 (doi:10.1155/2014/846964); Ward 1992; Jensen et al. 2001.\n"
    << "// Use: const material = createMaterial(); mesh.material = material; (README \"Use in three.js\").\n";
  if (!options.name.empty()) m << "// Material: " << sanitize_comment(options.name) << "\n";
  m << "import { ShaderMaterial, UniformsLib, UniformsUtils } from 'three';\n\n";
  m << "export const model = " << js_string(model) << ";\n";
  m << "export const mode = " << js_string(std::string(mode_name(mode))) << ";\n";
  m << "export const name = " << js_string(options.name) << ";\n";
  m << "// The material's parameters that the model reads in this mode (the core's table).\n";
  m << "export const parameters = Object.freeze({\n";
  for (const auto& p : param_table()) {
    if (!param_read(p, options.model, mode_bit(mode))) continue;
    const ParamValue v = get_param(options.material, p.name);
    m << "  " << p.name << ": ";
    if (const auto* c = std::get_if<Vec3>(&v))
      m << js_array(*c);
    else if (const auto* s = std::get_if<std::string>(&v))
      m << js_string(*s);
    else if (p.type == ParamType::Bool)
      m << (std::get<double>(v) != 0 ? "true" : "false");
    else if (p.type == ParamType::Enum) {
      const auto choices = param_choices(p);
      m << js_string(std::string(choices.at(static_cast<std::size_t>(std::get<double>(v)))));
    } else
      m << number(std::get<double>(v));
    m << ",\n";
  }
  m << "});\n";
  m << "// The shader's inputs (GLSL oss_<name>), the derived ones computed by the core.\n";
  m << "export const inputs = Object.freeze({\n";
  for (const auto& in : shader_inputs(options.model, options.material, options.isotropic && options.uniforms, lighting))
    m << "  " << in.name << ": " << (in.components == 1 ? number(in.value.x) : js_array(in.value)) << ",\n";
  m << "});\n\n";
  m << "const vertexShader = `"
    << js_template((thickness ? std::string("#define OSS_THICKNESS\n") : std::string()) + kVertex) << "`;\n\n";
  m << "const fragmentShader = `" << js_template(f.str()) << "`;\n\n";
  m << "// A THREE.ShaderMaterial lit by the scene's lights (lights: true). options:\n";
  if (!scene) {
    m << "//   light_L: the paper's light intensity L (default 1); the key light's colour is\n"
         "//     three.js's colour x intensity, without three.js's distance falloff (the model has its own)\n";
    if (directional)
      m << "//   light_distance: the key light's distance for the model's 1/dL terms (default 1, scene units)\n";
  }
  if (thickness)
    m << "//   thicknessMap, thicknessFactor: the thickness from a texture over the mesh's uv instead of the\n"
         "//     attribute: its G channel x thicknessFactor (default 1) x the mesh's scale, scene units\n"
         "//     (KHR_materials_volume's thickness texture; data, not colour: NoColorSpace)\n"
         "//   thicknessFrom: a material GLTFLoader made from KHR_materials_volume: its thicknessMap and\n"
         "//     thickness (createMaterial({ thicknessFrom: mesh.material }))\n";
  m << "//   anything else: ShaderMaterial parameters (side, clipping, ...).\n";
  m << "// material.oss holds model, mode, parameters and inputs";
  if (options.uniforms) m << "; material.oss.set(name, value) sets a table parameter that is a uniform";
  m << ".\n";
  m << "export function createMaterial(options = {}) {\n";
  m << "  const { light_L = 1.0, light_distance = 1.0, thicknessFrom = null, ...given } = options;\n";
  m << "  const { thicknessMap = thicknessFrom ? thicknessFrom.thicknessMap : null,\n"
       "    thicknessFactor = thicknessFrom ? thicknessFrom.thickness : 1.0, ...rest } = given;\n";
  m << "  if (thicknessFrom && !thicknessFrom.thicknessMap)\n"
       "    throw new Error(`OSS material: thicknessFrom: material '${thicknessFrom.name}' has no thicknessMap "
       "(a glTF exported with texture=True has one)`);\n";
  if (thickness)
    m << "  if (thicknessMap && (thicknessMap.channel || 0) !== 0)\n"
         "    throw new Error(`OSS material: thicknessMap: uv channel ${thicknessMap.channel}: only the first (uv) is "
         "read`);\n";
  else
    m << "  if (thicknessMap) throw new Error('OSS material: thicknessMap: this export reads no thickness (model "
      << model_name(options.model) << ", " << (scene ? "scene-lit" : "exact mode")
      << (options.thickness ? "" : ", --no-thickness") << ")');\n";
  m << "  const own = {\n";
  if (!scene) {
    m << "    oss_light_L: { value: light_L },\n";
    if (directional) m << "    oss_light_distance: { value: light_distance },\n";
  }
  for (const auto& u : uniforms)
    m << "    " << u.glsl_name << ": { value: " << (u.components == 1 ? number(u.value.x) : js_array(u.value))
      << " },\n";
  m << "  };\n";
  m << "  const material = new ShaderMaterial({\n"
       "    name: "
    // three.js writes the name into the shader (#define SHADER_NAME): the identifier, not the
    // user's text (a quote is outside GLSL's character set, a final backslash continues the line).
    << js_string("OSS " + model + (id.empty() ? "" : " " + id))
    << ",\n"
       "    uniforms: UniformsUtils.merge([UniformsLib.lights, own]),\n"
       "    vertexShader,\n"
       "    fragmentShader,\n"
       "    lights: true,\n";
  if (options.precision == Precision::mediump) m << "    precision: 'mediump',\n";
  m << "    ...rest,\n"
       "  });\n";
  if (thickness)
    m << "  if (thicknessMap) {\n"
         "    material.defines = { ...material.defines, OSS_THICKNESS_MAP: '' };\n"
         "    material.uniforms.oss_thickness_map = { value: thicknessMap };\n"
         "    material.uniforms.oss_thickness_factor = { value: thicknessFactor };\n"
         "  }\n";
  // Absent attributes read these, not a value another program left behind.
  m << "  material.defaultAttributeValues = { ...material.defaultAttributeValues, tangent: [0, 0, 0, 1]"
    << (thickness ? ", a_thickness: [0], _thickness: [0]" : "") << " };\n";
  m << "  const uniformOf = {";
  bool first = true;
  for (const auto& u : uniforms) {
    if (u.derived) continue;
    m << (first ? " " : ", ") << u.name << ": " << js_string(u.glsl_name);
    first = false;
  }
  m << (first ? "" : " ") << "};\n";
  m << "  material.oss = {\n"
       "    model, mode, parameters, inputs,\n"
       "    // Sets a per-pixel table parameter that this export has as a uniform; the\n"
       "    // derived inputs (f_d, sigma_tr, ...) come from the core: export again for those.\n"
       "    set(key, value) {\n"
       "      if (!(key in uniformOf)) throw new Error(`OSS material: '${key}' is not a uniform of this export "
       "(uniforms: ${Object.keys(uniformOf).join(', ') || 'none; export with --uniforms'})`);\n"
       "      material.uniforms[uniformOf[key]].value = value;\n"
       "    },\n"
       "  };\n"
       "  return material;\n"
       "}\n\n"
       "export default createMaterial;\n"
       "// The shader texts, for passes of one's own on the same geometry (a depth or normal pass).\n"
       "export { vertexShader, fragmentShader };\n";
  return m.str();
}

}  // namespace oss::glsl
