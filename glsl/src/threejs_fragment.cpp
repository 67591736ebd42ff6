// The three.js target's fragment shader (threejs_fragment.h).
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
#include "threejs_fragment.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace oss::glsl::threejs_detail {
namespace {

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

}  // namespace

ThreeExport plan_export(const Options& options) {
  ThreeExport e;
  if (options.target != Target::gles300)
    throw std::invalid_argument("the three.js target is GLSL ES 3.00 (WebGL 2): target must be gles300");
  if (options.snippet)
    throw std::invalid_argument("--snippet does not apply to the three.js target (it writes a whole material)");
  if (options.ocio)
    throw std::invalid_argument(
        "--ocio-view does not apply to the three.js target: three.js applies its renderer's "
        "tone mapping and output colour space");
  e.scene = options.lights > 0;
  e.lighting = e.scene ? Lighting::scene : Lighting::exact;
  e.thickness = options.thickness && reads_thickness(options.model, e.lighting);
  e.directional = !e.scene && options.light == LightType::directional;

  Options snip = options;
  snip.snippet = true;
  // Scene-lit: light arrays of N, gathered from three.js's RE_Direct calls.
  e.shader = generate(snip);
  e.id = options.name.empty() ? "" : sanitize_identifier(options.name);
  // The exact OSS with a thickness: node_oss_oss_thickness[_<id>] (README
  // "Exporting GLSL for an engine", --snippet), beside the snippet's node_oss_oss.
  e.node = !e.scene && e.thickness
               ? "node_oss_" + std::string(model_name(options.model)) + "_thickness" + (e.id.empty() ? "" : "_" + e.id)
               : e.shader.node_function;
  // Scene-lit: the per-point and per-light entries (scene_light.glsl, OssLitPoint).
  const std::string suffix = e.id.empty() ? "" : "_" + e.id;
  e.point_node = "node_oss_" + std::string(model_name(options.model)) + "_lit_point" + suffix;
  e.light_node = "node_oss_" + std::string(model_name(options.model)) + "_light" + suffix;
  e.ambient_node = "node_oss_" + std::string(model_name(options.model)) + "_ambient" + suffix;
  if (options.uniforms)
    for (const auto& in : shader_inputs(options.model, options.material, options.isotropic, e.lighting))
      e.uniforms.push_back({input_identifier(e.id, in.name), in.name, in.components, in.value, in.derived});

  return e;
}

std::string fragment_shader(const Options& options, const ThreeExport& e) {
  const bool scene = e.scene, thickness = e.thickness, directional = e.directional;
  const std::string &node = e.node, &point_node = e.point_node, &light_node = e.light_node,
                    &ambient_node = e.ambient_node;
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
  f << strip_preamble(e.shader.fragment);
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
  return f.str();
}

}  // namespace oss::glsl::threejs_detail
