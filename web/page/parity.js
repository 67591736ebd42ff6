// The three.js page of the parity test and the frame-time benchmark
// (tests/web/test_threejs.py, bench/threejs_frame_time.py; driven by
// web/run_page.mjs). window.ossRun() reads /work/config.json, renders each
// generated material (oss-glsl --target threejs) into float render targets
// and returns what it read back:
// - "<case>_points": the shading points of float textures (exact inputs,
//   the material's OSS_THREE_INPUTS define), lit by the config's lights;
// - "<case>_<mesh>": the material on a rasterised mesh (a sphere, the
//   character's head from glTF), and "gbuf_<mesh>_position" / "_normal": the
//   view-space position and normal the material's own vertex shader gives
//   there, for the reference;
// then draws the display grid (the README's screenshot) into the canvas, or,
// with config.bench, times frames at 1920x1080 instead.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { floatTarget, readFloats, toBase64 } from './readback.js';

const errors = [];

async function fetchFloats(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status}`);
  return new Float32Array(await r.arrayBuffer());
}

function dataTexture(data, w, h) {
  const t = new THREE.DataTexture(data, w, h, THREE.RGBAFormat, THREE.FloatType);
  t.minFilter = t.magFilter = THREE.NearestFilter;
  t.needsUpdate = true;
  return t;
}

// three.js lights from the config (linear colours, three.js's units: candela, lux;
// the ambient ones: AmbientLight and HemisphereLight of irradiance colour x
// intensity, LightProbe of SH irradiance coefficients l.sh, 9 x RGB).
function addLights(scene, lights) {
  for (const l of lights) {
    const color = new THREE.Color(...l.color);
    let light;
    if (l.type === 'ambient') {
      scene.add(new THREE.AmbientLight(color, l.intensity));
      continue;
    } else if (l.type === 'hemisphere') {
      light = new THREE.HemisphereLight(color, new THREE.Color(...l.ground), l.intensity);
      light.position.set(...l.position);  // the sky's direction, from the origin
      scene.add(light);
      continue;
    } else if (l.type === 'probe') {
      scene.add(new THREE.LightProbe(new THREE.SphericalHarmonics3().fromArray(l.sh.flat()), l.intensity));
      continue;
    } else if (l.type === 'point') light = new THREE.PointLight(color, l.intensity, l.distance ?? 0, l.decay ?? 2);
    else if (l.type === 'spot') light = new THREE.SpotLight(color, l.intensity, l.distance ?? 0, l.angle, l.penumbra, l.decay ?? 2);
    else if (l.type === 'directional') light = new THREE.DirectionalLight(color, l.intensity);
    else throw new Error(`light type ${l.type}`);
    light.position.set(...l.position);
    if (light.target) {
      light.target.position.set(...(l.target || [0, 0, 0]));
      scene.add(light.target);
    }
    scene.add(light);
  }
}

// The camera of every pass: at the origin looking down -Z, so view space is
// the config's space.
function camera(aspect = 1, fov = 90) {
  const c = new THREE.PerspectiveCamera(fov, aspect, 0.01, 100);
  c.updateMatrixWorld();
  return c;
}

async function loadMeshes(config) {
  const meshes = {};
  for (const m of config.meshes) {
    let geometry;
    if (m.kind === 'sphere') {
      geometry = new THREE.SphereGeometry(m.radius, m.segments[0], m.segments[1]);
    } else {
      const gltf = await new GLTFLoader().loadAsync(m.url);
      let found = null;
      gltf.scene.traverse((o) => { if (o.isMesh && !found) found = o; });
      if (!found) throw new Error(`${m.url}: no mesh`);
      found.updateWorldMatrix(true, false);
      geometry = found.geometry.clone().applyMatrix4(found.matrixWorld);
      geometry.computeBoundingBox();
      const box = geometry.boundingBox, size = new THREE.Vector3(), mid = new THREE.Vector3();
      box.getSize(size);
      box.getCenter(mid);
      geometry.translate(-mid.x, -mid.y, -mid.z);
      geometry.scale(m.height / size.y, m.height / size.y, m.height / size.y);
    }
    meshes[m.id] = { geometry, center: m.center, triangles: (geometry.index ? geometry.index.count : geometry.attributes.position.count) / 3 };
  }
  return meshes;
}

const GBUF_FRAGMENT = `
varying vec3 vViewPosition;
varying vec3 vNormal;
void main() {
#ifdef OSS_GBUF_NORMAL
  gl_FragColor = vec4( normalize( vNormal ), 1.0 );
#else
  gl_FragColor = vec4( - vViewPosition, 1.0 );
#endif
}`;

async function parity(renderer, config, modules, meshes, outputs, report) {
  const P = config.points;
  const tex = {};
  for (const k of ['position', 'normal', 'tangent']) tex[k] = dataTexture(await fetchFloats(`/work/${P[k]}`), P.width, P.height);
  const pointsTarget = floatTarget(P.width, P.height);
  const R = config.raster;
  const rasterTarget = floatTarget(R.width, R.height);
  const cam = camera();
  report.cases = {};
  for (const c of config.cases) {
    const mod = modules[c.id];
    const t0 = performance.now();
    // Exact inputs: a plane over the whole target; the fragment reads the point at gl_FragCoord.
    const material = mod.createMaterial(c.options || {});
    for (const [k, v] of Object.entries(c.set || {})) material.oss.set(k, v);
    material.defines.OSS_THREE_INPUTS = 1;
    material.uniforms.oss_input_position = { value: tex.position };
    material.uniforms.oss_input_normal = { value: tex.normal };
    material.uniforms.oss_input_tangent = { value: tex.tangent };
    const scene = new THREE.Scene();
    addLights(scene, config.lights[c.mode]);
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(4, 4), material);
    plane.position.set(0, 0, -1);
    scene.add(plane);
    outputs[`${c.id}_points`] = toBase64(readFloats(renderer, scene, cam, pointsTarget));
    const t1 = performance.now();
    // Rasterised: the material on each mesh.
    const meshMaterial = mod.createMaterial(c.options || {});
    for (const [k, v] of Object.entries(c.set || {})) meshMaterial.oss.set(k, v);
    for (const [id, m] of Object.entries(meshes)) {
      const s = new THREE.Scene();
      addLights(s, config.lights[c.mode]);
      const mesh = new THREE.Mesh(m.geometry, meshMaterial);
      mesh.position.set(...m.center);
      s.add(mesh);
      outputs[`${c.id}_${id}`] = toBase64(readFloats(renderer, s, cam, rasterTarget));
      if (c.shadow && id === c.shadow.mesh) {
        // The same with three.js's shadow map: light c.shadow.light casts, an occluder
        // (seen by the shadow camera only, layer 1) hides the mesh from it.
        renderer.shadowMap.enabled = true;
        const light = s.children.filter((o) => o.isLight)[c.shadow.light];
        light.castShadow = true;
        light.shadow.mapSize.set(1024, 1024);
        light.shadow.camera.layers.enable(1);
        mesh.receiveShadow = true;
        const o = c.shadow.occluder;
        const occluder = new THREE.Mesh(new THREE.PlaneGeometry(o.size, o.size),
          new THREE.MeshBasicMaterial({ side: THREE.DoubleSide }));
        occluder.position.set(...o.center);
        occluder.lookAt(new THREE.Vector3(...o.center).add(new THREE.Vector3(...o.normal)));
        occluder.castShadow = true;
        occluder.layers.set(1);
        s.add(occluder);
        outputs[`${c.id}_${id}_shadowed`] = toBase64(readFloats(renderer, s, cam, rasterTarget));
        renderer.shadowMap.enabled = false;
      }
    }
    report.cases[c.id] = { module: c.module, points_ms: t1 - t0, meshes_ms: performance.now() - t1,
      parameters: mod.parameters, inputs: mod.inputs, model: mod.model, mode: mod.mode,
      program: material.name };
  }
  // config.lambert: three.js's MeshLambertMaterial of colour config.lambert.color
  // beside the case config.lambert.case on the sphere, under config.lambert.lights
  // (ambient lights only): its RE_IndirectDiffuse, irradiance x colour / pi.
  if (config.lambert) {
    const L = config.lambert;
    const m = meshes[L.mesh];
    for (const [what, material] of [['lambert', new THREE.MeshLambertMaterial({ color: new THREE.Color(...L.color) })],
      ['oss', modules[L.case].createMaterial({})]]) {
      const s = new THREE.Scene();
      addLights(s, L.lights);
      const mesh = new THREE.Mesh(m.geometry, material);
      mesh.position.set(...m.center);
      s.add(mesh);
      outputs[`lambert_${what}`] = toBase64(readFloats(renderer, s, cam, rasterTarget));
    }
  }
  // The reference's inputs: the position and normal that the material's
  // vertex shader interpolates (the first case's: every case's is the same).
  const vs = modules[config.cases[0].id].vertexShader;
  for (const [id, m] of Object.entries(meshes)) {
    for (const what of ['position', 'normal']) {
      const g = new THREE.ShaderMaterial({ vertexShader: vs, fragmentShader: GBUF_FRAGMENT,
        defines: what === 'normal' ? { OSS_GBUF_NORMAL: 1 } : {} });
      const s = new THREE.Scene();
      const mesh = new THREE.Mesh(m.geometry, g);
      mesh.position.set(...m.center);
      s.add(mesh);
      outputs[`gbuf_${id}_${what}`] = toBase64(readFloats(renderer, s, cam, rasterTarget));
    }
  }
}

// The README's picture: each model on the head and the sphere, scene-lit.
function display(renderer, config, modules, meshes) {
  const D = config.display;
  const view = document.getElementById('view');
  renderer.setPixelRatio(1);
  renderer.setSize(D.cell * D.cases.length, D.cell * 2);
  renderer.setScissorTest(true);
  renderer.setClearColor(0x202020, 1);
  const cam = camera(1, D.fov);
  D.cases.forEach((caseId, col) => {
    const c = config.cases.find((x) => x.id === caseId);
    ['head', 'sphere'].forEach((meshId, row) => {
      const s = new THREE.Scene();
      addLights(s, config.lights[c.mode]);
      const mesh = new THREE.Mesh(meshes[meshId].geometry, modules[caseId].createMaterial(c.options || {}));
      mesh.position.set(...((D.centers && D.centers[meshId]) || meshes[meshId].center));
      s.add(mesh);
      const x = col * D.cell, y = (1 - row) * D.cell;  // WebGL's origin: bottom left
      renderer.setViewport(x, y, D.cell, D.cell);
      renderer.setScissor(x, y, D.cell, D.cell);
      renderer.clear();
      renderer.render(s, cam);
    });
    const label = document.createElement('div');
    label.className = 'label';
    label.style.left = `${col * D.cell}px`;
    label.style.top = '0px';
    label.textContent = D.labels[col];
    view.appendChild(label);
  });
  renderer.setScissorTest(false);
}

// Frame times at config.bench's resolution: each case's material on a sphere,
// frames interleaved between the cases; a 1-pixel readPixels ends each frame
// (the GPU's work included).
function bench(renderer, config, modules) {
  const B = config.bench;
  renderer.setPixelRatio(1);
  renderer.setSize(B.width, B.height);
  renderer.setClearColor(0x000000, 0);  // alpha 0 where the sphere is not
  const gl = renderer.getContext();
  const cam = new THREE.PerspectiveCamera(B.fov, B.width / B.height, 0.1, 100);
  cam.updateMatrixWorld();
  const geometry = new THREE.SphereGeometry(1, B.segments[0], B.segments[1]);
  const scenes = config.cases.map((c) => {
    const s = new THREE.Scene();
    addLights(s, config.lights[c.mode]);
    // c.builtin: one of three.js's own materials, for comparison.
    const material = c.builtin === 'standard' ? new THREE.MeshStandardMaterial({ color: 0xc08060, roughness: 0.5 })
      : c.builtin === 'lambert' ? new THREE.MeshLambertMaterial({ color: 0xc08060 })
        : modules[c.id].createMaterial(c.options || {});
    const mesh = new THREE.Mesh(geometry, material);
    mesh.position.set(0, 0, -B.distance);
    s.add(mesh);
    return s;
  });
  const px = new Uint8Array(4);
  const frame = (s) => {
    const t = performance.now();
    renderer.render(s, cam);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    return performance.now() - t;
  };
  // Coverage of the frame: a count of the lit pixels of one frame.
  renderer.render(scenes[0], cam);
  const all = new Uint8Array(B.width * B.height * 4);
  gl.readPixels(0, 0, B.width, B.height, gl.RGBA, gl.UNSIGNED_BYTE, all);
  let covered = 0;
  for (let i = 3; i < all.length; i += 4) if (all[i]) ++covered;
  for (let w = 0; w < B.warmup; ++w) scenes.forEach(frame);
  const times = scenes.map(() => []);
  for (let f = 0; f < B.frames; ++f) scenes.forEach((s, i) => times[i].push(frame(s)));
  const tris = geometry.index.count / 3;
  return { triangles: tris, coverage: covered / (B.width * B.height), width: B.width, height: B.height,
    frames: Object.fromEntries(config.cases.map((c, i) => [c.id, times[i]])) };
}

window.ossRun = async function ossRun() {
  const config = await (await fetch('/work/config.json')).json();
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  view.appendChild(renderer.domElement);
  // renderer.compile() alone hides shader errors until a draw: collect them from the first render.
  renderer.debug.onShaderError = (gl, program, vs, fs) => {
    const log = [gl.getProgramInfoLog(program), gl.getShaderInfoLog(vs), gl.getShaderInfoLog(fs)].filter(Boolean).join('\n');
    errors.push(`shader error: ${log.trim()}`);
  };
  const gl = renderer.getContext();
  const report = { three: THREE.REVISION, renderer: gl.getParameter(gl.VERSION),
    unmasked_renderer: (() => { const e = gl.getExtension('WEBGL_debug_renderer_info'); return e ? gl.getParameter(e.UNMASKED_RENDERER_WEBGL) : ''; })(),
    float_targets: !!gl.getExtension('EXT_color_buffer_float'), errors };
  const outputs = {};
  try {
    const t0 = performance.now();
    const modules = {};
    for (const c of config.cases) if (c.module) modules[c.id] = await import(c.module);
    const meshes = await loadMeshes(config);
    report.meshes = Object.fromEntries(Object.entries(meshes).map(([k, m]) => [k, { triangles: m.triangles }]));
    if (config.bench) {
      report.bench = bench(renderer, config, modules);
    } else {
      await parity(renderer, config, modules, meshes, outputs, report);
      display(renderer, config, modules, meshes);
    }
    report.total_ms = performance.now() - t0;
  } catch (e) {
    errors.push(`page: ${e.stack || e}`);
  }
  return { outputs, report };
};
