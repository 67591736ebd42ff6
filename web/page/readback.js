// What the test pages (parity.js, gltf_thickness.js, head_to_head.js) share:
// the float render targets they render into, their read-back, and the base64
// text that carries the floats to web/run_page.mjs.
import * as THREE from 'three';

export function toBase64(floats) {
  const bytes = new Uint8Array(floats.buffer, floats.byteOffset, floats.byteLength);
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

// An RGBA float render target with a depth buffer, sampled nearest.
export function floatTarget(w, h) {
  return new THREE.WebGLRenderTarget(w, h, { type: THREE.FloatType, format: THREE.RGBAFormat,
    minFilter: THREE.NearestFilter, magFilter: THREE.NearestFilter, depthBuffer: true });
}

// Renders `scene` through `cam` into `target` (cleared to transparent black)
// and returns its pixels, RGBA floats, bottom row first.
export function readFloats(renderer, scene, cam, target) {
  renderer.setRenderTarget(target);
  renderer.setClearColor(0x000000, 0);
  renderer.clear();
  renderer.render(scene, cam);
  const out = new Float32Array(target.width * target.height * 4);
  renderer.readRenderTargetPixels(target, 0, 0, target.width, target.height, out);
  renderer.setRenderTarget(null);
  return out;
}
