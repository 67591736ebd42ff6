import * as THREE from 'three';
import { createMaterial } from './skin.js';  // oss-glsl --target threejs ... -o skin.js

const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setSize(innerWidth, innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(40, innerWidth / innerHeight, 0.01, 100);
camera.position.set(0, 0, 1.5);
const key = new THREE.PointLight(0xfff0e0, 3);  // candela
key.position.set(1, 1, 1);
const rim = new THREE.SpotLight(0xc0d0ff, 8, 0, 0.5, 0.3);
rim.position.set(-1, 1, -1.5);
scene.add(key, rim, new THREE.DirectionalLight(0xffffff, 0.3));
const skin = createMaterial();  // a THREE.ShaderMaterial; skin.oss.parameters has its values
scene.add(new THREE.Mesh(new THREE.SphereGeometry(0.3, 128, 64), skin));
renderer.setAnimationLoop(() => renderer.render(scene, camera));
