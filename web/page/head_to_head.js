// The page of bench/threejs_head_to_head.py (driven by web/run_page.mjs): the
// classic scenes exported by bench/export_classic_gltf.py (glTF with the
// thickness bake as `_THICKNESS` and a KHR_materials_volume thickness texture;
// the camera and point lights of each frame in a JSON), each material on the
// same mesh, camera and lights, rendered into a float render target and read
// back (linear radiance, alpha the coverage):
// - "oss", "oss_fitted": the scene-lit modules of oss-glsl --target threejs
//   (the attribute _thickness; the ambient light through the module's
//   RE_IndirectDiffuse, its ambient entry);
// - "standard": MeshStandardMaterial, colour the medium's total diffuse
//   reflectance, and its basis "standard_1" (colour white) and "standard_0"
//   (black) for the per-channel gain fit (the render is affine in the colour);
// - "sss": three.js's SubsurfaceScatteringShader (Phong + its translucency
//   term over `thicknessMap`, here exp(-sigma_tr,red t) of the glTF's
//   thickness texture), with its basis "sss_d" (diffuse white, thicknessColor
//   black), "sss_t" (diffuse black, thicknessColor white), "sss_0" (both black);
// then frame times of the materials at config.time's size, interleaved, a
// 1-pixel readPixels ending each frame.
// Lights: a PointLight of intensity P / (4 pi) cd, decay 2, per Blender point
// light of P W (docs/threejs.md); the grey world as an AmbientLight of
// irradiance pi x grey (what an unoccluded uniform sky of that radiance gives).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { floatTarget, readFloats, toBase64 } from './readback.js';
import { SubsurfaceScatteringShader } from 'three/addons/shaders/SubsurfaceScatteringShader.js';

// The glTF's thickness texture (8-bit G x factor, scene units) as the SSS
// shader's translucency map: R = exp(-sigma t), sigma per scene unit.
function translucencyMap(map, factor, sigma) {
  const img = map.image;
  const canvas = new OffscreenCanvas(img.width, img.height);
  const ctx = canvas.getContext('2d');
  ctx.drawImage(img, 0, 0);
  const src = ctx.getImageData(0, 0, img.width, img.height).data;
  const out = new Uint8Array(img.width * img.height * 4);
  for (let i = 0; i < src.length; i += 4) {
    const v = Math.round(255 * Math.exp(-sigma * (src[i + 1] / 255) * factor));
    out[i] = out[i + 1] = out[i + 2] = v;
    out[i + 3] = 255;
  }
  const tex = new THREE.DataTexture(out, img.width, img.height, THREE.RGBAFormat, THREE.UnsignedByteType);
  tex.flipY = false;  // glTF's orientation, as GLTFLoader's texture
  tex.colorSpace = THREE.NoColorSpace;
  tex.magFilter = THREE.LinearFilter;
  tex.minFilter = THREE.LinearMipmapLinearFilter;
  tex.generateMipmaps = true;
  tex.wrapS = map.wrapS;
  tex.wrapT = map.wrapT;
  tex.needsUpdate = true;
  return tex;
}

function sssMaterial(p, diffuse, thicknessColor, map) {
  const uniforms = THREE.UniformsUtils.clone(SubsurfaceScatteringShader.uniforms);
  uniforms.diffuse.value = new THREE.Color(...diffuse);
  uniforms.shininess.value = p.shininess;
  uniforms.thicknessMap.value = map;
  uniforms.thicknessColor.value = new THREE.Color(...thicknessColor);
  for (const k of ['thicknessDistortion', 'thicknessAmbient', 'thicknessAttenuation', 'thicknessPower',
    'thicknessScale']) uniforms[k].value = p[k];
  return new THREE.ShaderMaterial({ uniforms, vertexShader: SubsurfaceScatteringShader.vertexShader,
    fragmentShader: SubsurfaceScatteringShader.fragmentShader, lights: true });
}

// Babylon.js (@babylonjs/core, its ES modules): PBRMaterial with subSurface
// translucency on the same geometry (three.js's loaded glTF: positions,
// normals, uv, indices), the same thickness texture (glTF style: G x
// maximumThickness), camera and lights (PointLight in candela, physical
// falloff; the grey world as a HemisphericLight of intensity grey, sky and
// ground white: Babylon's hemispheric term is albedo x intensity, no 1 / pi).
// Renders into a float RenderTargetTexture (image processing by post process,
// none attached: linear radiance); "babylon" (the documented mapping),
// "babylon_pbr" (translucency off) and the basis "babylon_a" (albedo white,
// tint black), "babylon_t" (albedo black, tint white), "babylon_0" (both black),
// and translucency off: "babylon_d" (albedo white), "babylon_s" (black). With
// translucency Babylon 9 scales the diffuse reflection by (1 -
// translucencyIntensity) and adds the transmitted light.
async function babylonModules() {
  const B = '/node_modules/@babylonjs/core/';
  const mods = await Promise.all(['Engines/engine.js', 'scene.js', 'Cameras/targetCamera.js', 'Lights/pointLight.js',
    'Lights/hemisphericLight.js', 'Materials/PBR/pbrMaterial.js', 'Meshes/mesh.js', 'Meshes/mesh.vertexData.js',
    'Materials/Textures/rawTexture.js', 'Materials/Textures/renderTargetTexture.js', 'Maths/math.color.js',
    'Maths/math.vector.js', 'Engines/constants.js'].map((f) => import(B + f)));
  return Object.assign({}, ...mods);
}

function babylonScene(BJ, engine, mesh3, texData, sc, view) {
  const scene = new BJ.Scene(engine);
  scene.useRightHandedSystem = true;  // glTF's and three.js's axes
  scene.imageProcessingConfiguration.applyByPostProcess = true;  // no post process: linear output
  scene.clearColor = new BJ.Color4(0, 0, 0, 0);
  const g = mesh3.geometry;
  const vd = new BJ.VertexData();
  vd.positions = Array.from(g.attributes.position.array);
  vd.normals = Array.from(g.attributes.normal.array);
  vd.uvs = Array.from(g.attributes.uv.array);
  vd.indices = Array.from(g.index.array);
  const mesh = new BJ.Mesh('m', scene);
  vd.applyToMesh(mesh);
  for (const l of view.lights) {
    const light = new BJ.PointLight(l.name, new BJ.Vector3(...l.position), scene);
    light.diffuse = new BJ.Color3(...l.color);
    light.specular = new BJ.Color3(...l.color);
    light.intensity = l.power_w / (4 * Math.PI);
  }
  const hemi = new BJ.HemisphericLight('world', new BJ.Vector3(0, 1, 0), scene);
  hemi.diffuse = new BJ.Color3(1, 1, 1);
  hemi.groundColor = new BJ.Color3(1, 1, 1);
  hemi.specular = new BJ.Color3(0, 0, 0);
  hemi.intensity = sc.world_grey;
  const c = view.camera;
  const cam = new BJ.TargetCamera('cam', new BJ.Vector3(...c.position), scene);
  cam.upVector = new BJ.Vector3(...c.up);
  cam.setTarget(new BJ.Vector3(c.position[0] + c.look[0], c.position[1] + c.look[1], c.position[2] + c.look[2]));
  cam.fov = c.fov * Math.PI / 180;
  cam.minZ = c.near;
  cam.maxZ = c.far;
  scene.activeCamera = cam;
  const tex = new BJ.RawTexture(texData.data, texData.width, texData.height, BJ.Constants.TEXTUREFORMAT_RGBA, scene,
    true, false, BJ.Constants.TEXTURE_TRILINEAR_SAMPLINGMODE);
  const p = sc.babylon;
  const make = (albedo, tint, translucency) => {
    const m = new BJ.PBRMaterial('pbr', scene);
    m.albedoColor = new BJ.Color3(...albedo);
    m.metallic = 0;
    m.roughness = p.roughness;
    m.maxSimultaneousLights = 8;
    m.backFaceCulling = false;
    if (translucency) {
      const ss = m.subSurface;
      ss.isTranslucencyEnabled = true;
      ss.translucencyIntensity = 1;
      ss.thicknessTexture = tex;
      ss.useGltfStyleTextures = true;
      ss.minimumThickness = 0;
      ss.maximumThickness = texData.factor;
      ss.tintColor = new BJ.Color3(...tint);
      ss.diffusionDistance = new BJ.Color3(...p.diffusionDistance);
    }
    return m;
  };
  const mats = { babylon: make(p.albedo, p.tint, true), babylon_pbr: make(p.albedo, p.tint, false),
    babylon_a: make([1, 1, 1], [0, 0, 0], true), babylon_t: make([0, 0, 0], [1, 1, 1], true),
    babylon_0: make([0, 0, 0], [0, 0, 0], true), babylon_d: make([1, 1, 1], [0, 0, 0], false),
    babylon_s: make([0, 0, 0], [0, 0, 0], false) };
  return { scene, mesh, cam, mats };
}

async function runBabylon(config, sc, mesh3, from, outputs, report) {
  const BJ = await babylonModules();
  const W = config.width, H = config.height;
  const canvas = document.createElement('canvas');
  canvas.width = W;
  canvas.height = H;
  document.body.appendChild(canvas);
  const engine = new BJ.Engine(canvas, false, { preserveDrawingBuffer: true, stencil: true });
  const img = from.thicknessMap.image;
  const c2 = new OffscreenCanvas(img.width, img.height).getContext('2d');
  c2.drawImage(img, 0, 0);
  const texData = { data: new Uint8Array(c2.getImageData(0, 0, img.width, img.height).data.buffer), width: img.width,
    height: img.height, factor: from.thickness };
  for (const [frame, view] of Object.entries(sc.views)) {
    const b = babylonScene(BJ, engine, mesh3, texData, sc, view);
    const rtt = new BJ.RenderTargetTexture('rt', { width: W, height: H }, b.scene, false, true,
      BJ.Constants.TEXTURETYPE_FLOAT, false, BJ.Constants.TEXTURE_NEAREST_SAMPLINGMODE);
    rtt.renderList = [b.mesh];
    rtt.activeCamera = b.cam;
    rtt.clearColor = new BJ.Color4(0, 0, 0, 0);
    for (const [id, m] of Object.entries(b.mats)) {
      b.mesh.material = m;
      await b.scene.whenReadyAsync();
      for (let k = 0; k < 100 && !m.isReady(b.mesh); ++k) await new Promise((ok) => setTimeout(ok, 20));
      rtt.render();
      const px = await rtt.readPixels();
      outputs[`${sc.name}_${frame}_${id}`] = toBase64(new Float32Array(px.buffer, px.byteOffset, W * H * 4));
    }
    if (String(frame) === String(sc.time_frame)) {
      const T = config.time;
      engine.setSize(T.width, T.height);
      const gl = engine._gl;
      const pix = new Uint8Array(4);
      const ids = ['babylon_pbr', 'babylon'];
      const frameOf = (id) => {
        b.mesh.material = b.mats[id];
        const t = performance.now();
        b.scene.render();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pix);
        return performance.now() - t;
      };
      for (const id of ids) { b.mesh.material = b.mats[id]; await b.scene.whenReadyAsync(); }
      b.timing = { frameOf, ids };
      engine.setSize(W, H);
      sc._babylon = b;
    } else {
      b.scene.dispose();
    }
  }
  report.babylon = BJ.Engine.Version;
  return { engine, T: config.time };
}

function buildScene(mesh, view, grey) {
  const scene = new THREE.Scene();
  scene.add(mesh);
  for (const l of view.lights) {
    const light = new THREE.PointLight(new THREE.Color(...l.color), l.power_w / (4 * Math.PI), 0, 2);
    light.position.set(...l.position);
    scene.add(light);
  }
  scene.add(new THREE.AmbientLight(0xffffff, Math.PI * grey));
  const c = view.camera;
  const cam = new THREE.PerspectiveCamera(c.fov, c.resolution[0] / c.resolution[1], c.near, c.far);
  cam.position.set(...c.position);
  cam.up.set(...c.up);
  cam.lookAt(c.position[0] + c.look[0], c.position[1] + c.look[1], c.position[2] + c.look[2]);
  cam.updateMatrixWorld();
  return { scene, cam };
}

window.ossRun = async () => {
  const config = await (await fetch('/work/config.json')).json();
  const errors = [];
  const renderer = new THREE.WebGLRenderer({ antialias: false });
  renderer.debug.onShaderError = (gl, program, vs, fs) => {
    errors.push(`shader error: ${[gl.getProgramInfoLog(program), gl.getShaderInfoLog(vs), gl.getShaderInfoLog(fs)]
      .filter(Boolean).join('\n').trim()}`);
  };
  renderer.setPixelRatio(1);
  const W = config.width, H = config.height;
  renderer.setSize(W, H);
  document.getElementById('view').appendChild(renderer.domElement);
  const gl = renderer.getContext();
  const target = floatTarget(W, H);
  const read = (scene, cam) => toBase64(readFloats(renderer, scene, cam, target));
  const outputs = {};
  const report = { three: THREE.REVISION, errors, scenes: {}, times: {} };
  for (const sc of config.scenes) {
    const gltf = await new GLTFLoader().loadAsync(`/work/${sc.glb}`);
    let mesh = null;
    gltf.scene.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
    mesh.updateMatrixWorld(true);
    const from = mesh.material;
    const mats = {};
    for (const [id, module] of Object.entries(sc.oss)) {
      const m = await import(`/work/${module}`);
      mats[id] = m.createMaterial();
    }
    const s = sc.standard;
    const standard = (c) => new THREE.MeshStandardMaterial({ color: new THREE.Color(...c), roughness: s.roughness,
      metalness: 0 });
    mats.standard = standard(s.color);
    mats.standard_1 = standard([1, 1, 1]);
    mats.standard_0 = standard([0, 0, 0]);
    const p = sc.sss;
    const tmap = translucencyMap(from.thicknessMap, from.thickness, p.sigma);
    mats.sss = sssMaterial(p, p.diffuse, p.thicknessColor, tmap);
    mats.sss_d = sssMaterial(p, [1, 1, 1], [0, 0, 0], tmap);
    mats.sss_t = sssMaterial(p, [0, 0, 0], [1, 1, 1], tmap);
    mats.sss_0 = sssMaterial(p, [0, 0, 0], [0, 0, 0], tmap);
    report.scenes[sc.name] = { vertices: mesh.geometry.attributes.position.count,
      triangles: (mesh.geometry.index ? mesh.geometry.index.count : mesh.geometry.attributes.position.count) / 3,
      attributes: Object.keys(mesh.geometry.attributes), thickness_factor: from.thickness,
      thickness_map: from.thicknessMap ? [from.thicknessMap.image.width, from.thicknessMap.image.height] : null };
    for (const [frame, view] of Object.entries(sc.views)) {
      const { scene, cam } = buildScene(mesh, view, sc.world_grey);
      for (const [id, mat] of Object.entries(mats)) {
        mesh.material = mat;
        outputs[`${sc.name}_${frame}_${id}`] = read(scene, cam);
      }
    }
    // Frame times: the materials that the table reports, at config.time's size, interleaved.
    const T = config.time;
    const view = sc.views[String(sc.time_frame)];
    const { scene, cam } = buildScene(mesh, view, sc.world_grey);
    cam.aspect = T.width / T.height;
    cam.updateProjectionMatrix();
    renderer.setSize(T.width, T.height);
    renderer.setClearColor(0x000000, 0);
    const px = new Uint8Array(4);
    const ids = T.materials.filter((id) => mats[id]);
    const frameOf = (id) => {
      mesh.material = mats[id];
      const t = performance.now();
      renderer.render(scene, cam);
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
      return performance.now() - t;
    };
    let bab = null;
    if (config.babylon) {
      const got = await runBabylon(config, sc, mesh, from, outputs, report);
      bab = { engine: got.engine, b: sc._babylon };
      bab.engine.setSize(T.width, T.height);
    }
    const babIds = bab ? bab.b.timing.ids : [];
    const times = Object.fromEntries([...ids, ...babIds].map((id) => [id, []]));
    const round = (keep) => {
      ids.forEach((id) => { const t = frameOf(id); if (keep) times[id].push(t); });
      babIds.forEach((id) => { const t = bab.b.timing.frameOf(id); if (keep) times[id].push(t); });
    };
    for (let w = 0; w < T.warmup; ++w) round(false);
    for (let f = 0; f < T.frames; ++f) round(true);
    report.times[sc.name] = { frame: sc.time_frame, width: T.width, height: T.height, frames: times };
    if (bab) { bab.b.scene.dispose(); bab.engine.dispose(); delete sc._babylon; }
    renderer.setSize(W, H);
  }
  report.unmasked_renderer = (() => {
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  })();
  return { outputs, report };
};
