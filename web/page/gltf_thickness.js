// The page of tests/web/test_gltf_thickness.py (driven by web/run_page.mjs):
// loads /work/<config.gltf> (the add-on's export, each mesh with the vertex
// attribute _THICKNESS) with GLTFLoader, assigns the generated material
// (/work/<config.module>, oss-glsl --target threejs) to every mesh as a user
// would, back-lights it and reads back float render targets:
// - "lit": the material on the loaded meshes (GLTFLoader's _thickness read);
// - "flat": the same with _thickness removed from the geometries (thickness 0);
// - "gbuf_position" (view-space position, the interpolated thickness in w)
//   and "gbuf_normal": what the material's own vertex shader interpolates,
//   for the core's reference;
// - with config.gltf_texture (the same meshes exported with texture=True: a
//   KHR_materials_volume thickness texture each): "map", the material made
//   with createMaterial({ thicknessFrom: mesh.material }) (GLTFLoader's
//   MeshPhysicalMaterial: thicknessMap, thickness) on those meshes, their
//   _thickness attribute deleted, and "gbuf_map" (the thickness that map gives
//   each pixel in w);
// then draws the lit meshes into the canvas (the test's screenshot).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { floatTarget, readFloats, toBase64 } from './readback.js';

const GBUF_FRAGMENT = `
varying vec3 vViewPosition;
varying vec3 vNormal;
varying float vOssThickness;
#ifdef OSS_THICKNESS_MAP
varying vec2 vOssUv;
uniform sampler2D oss_thickness_map;
uniform float oss_thickness_factor;
#endif
void main() {
#ifdef OSS_GBUF_NORMAL
  gl_FragColor = vec4( normalize( vNormal ), 1.0 );
#elif defined( OSS_THICKNESS_MAP )
  gl_FragColor = vec4( - vViewPosition, texture( oss_thickness_map, vOssUv ).g * oss_thickness_factor * vOssThickness );
#else
  gl_FragColor = vec4( - vViewPosition, vOssThickness );
#endif
}`;

window.ossRun = async () => {
  const config = await (await fetch('/work/config.json')).json();
  const { createMaterial, vertexShader } = await import(`/work/${config.module}`);
  const errors = [];
  const renderer = new THREE.WebGLRenderer({ antialias: false });
  renderer.debug.onShaderError = (gl, program, vs, fs) => errors.push(`shader error: ${gl.getProgramInfoLog(program)}`);
  renderer.setPixelRatio(1);
  const W = config.raster;
  renderer.setSize(W, W);
  document.getElementById('view').appendChild(renderer.domElement);

  // The route of docs/threejs.md: load, assign.
  const gltf = await new GLTFLoader().loadAsync(`/work/${config.gltf}`);
  const material = createMaterial();
  const meshes = [];
  gltf.scene.traverse((o) => { if (o.isMesh) { o.material = material; meshes.push(o); } });
  gltf.scene.position.set(...config.offset);
  const scene = new THREE.Scene();
  scene.add(gltf.scene);
  for (const l of config.lights) {
    const light = new THREE.PointLight(new THREE.Color(...l.color), l.intensity, 0, 2);
    light.position.set(...l.position);
    scene.add(light);
  }
  const cam = new THREE.PerspectiveCamera(config.fov, 1, 0.01, 10);
  cam.updateMatrixWorld();
  const target = floatTarget(W, W);
  const read = () => toBase64(readFloats(renderer, scene, cam, target));
  const report = { meshes: meshes.map((m) => ({ name: m.name, attributes: Object.keys(m.geometry.attributes),
    vertices: m.geometry.attributes.position.count })), errors };
  const outputs = { lit: read() };
  for (const what of ['position', 'normal']) {
    const g = new THREE.ShaderMaterial({ vertexShader, fragmentShader: GBUF_FRAGMENT,
      defines: what === 'normal' ? { OSS_GBUF_NORMAL: 1 } : {} });
    g.defaultAttributeValues = { ...g.defaultAttributeValues, a_thickness: [0], _thickness: [0] };
    for (const m of meshes) m.material = g;
    outputs[`gbuf_${what}`] = read();
  }
  const saved = meshes.map((m) => m.geometry.attributes._thickness);
  for (const m of meshes) {
    m.material = material;
    m.geometry.deleteAttribute('_thickness');
  }
  outputs.flat = read();
  meshes.forEach((m, i) => { if (saved[i]) m.geometry.setAttribute('_thickness', saved[i]); });
  if (config.gltf_texture) {
    // The texture route: the glTF's KHR_materials_volume thickness texture, no attribute.
    const tex = await new GLTFLoader().loadAsync(`/work/${config.gltf_texture}`);
    const texMeshes = [];
    tex.scene.traverse((o) => { if (o.isMesh) texMeshes.push(o); });
    report.texture_meshes = texMeshes.map((m) => ({ name: m.name, material: m.material.type,
      thickness: m.material.thickness, map: !!m.material.thicknessMap,
      colorSpace: m.material.thicknessMap && m.material.thicknessMap.colorSpace,
      flipY: m.material.thicknessMap && m.material.thicknessMap.flipY }));
    const gbuf = [];
    for (const m of texMeshes) {
      const from = m.material;
      m.material = createMaterial({ thicknessFrom: from });
      m.geometry.deleteAttribute('_thickness');
      gbuf.push(new THREE.ShaderMaterial({ vertexShader, fragmentShader: GBUF_FRAGMENT,
        defines: { OSS_THICKNESS_MAP: '' },
        uniforms: { oss_thickness_map: { value: from.thicknessMap }, oss_thickness_factor: { value: from.thickness } } }));
    }
    scene.remove(gltf.scene);
    tex.scene.position.set(...config.offset);
    scene.add(tex.scene);
    outputs.map = read();
    const own = texMeshes.map((m) => m.material);
    texMeshes.forEach((m, i) => { m.material = gbuf[i]; });
    outputs.gbuf_map = read();
    texMeshes.forEach((m, i) => { m.material = own[i]; });
    scene.remove(tex.scene);
    scene.add(gltf.scene);
  }
  report.three = THREE.REVISION;
  report.unmasked_renderer = (() => {
    const gl = renderer.getContext();
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  })();
  // The screenshot: the lit render, on screen (three.js's tone mapping off, sRGB output).
  renderer.setClearColor(0x000000, 1);
  renderer.render(scene, cam);
  return { outputs, report };
};
