// The final surfaces, from the PLY meshes pinholed serves, in a view the
// mouse rotates (drag), zooms (wheel) and pans (right drag). Loaded on
// demand: three.js is most of the page's weight.
import * as THREE from 'three';
import { PLYLoader } from 'three/examples/jsm/loaders/PLYLoader.js';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

export function showSurfaces(root, meshes) {
  const width = root.clientWidth || 480;
  const height = root.clientHeight || 260;
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(width, height);
  root.replaceChildren(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x101418);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(1, 2, 3);
  scene.add(sun);
  const loader = new PLYLoader();
  const bounds = new THREE.Box3();
  // meshes: [{buffer (a PLY file), rgb: [r, g, b] 0-255}]
  for (const { buffer, rgb } of meshes) {
    const geometry = loader.parse(buffer);
    geometry.computeVertexNormals();
    const [r, g, b] = rgb;
    const material = new THREE.MeshStandardMaterial({ color: new THREE.Color(r / 255, g / 255, b / 255),
                                                      roughness: 0.55, metalness: 0.05, side: THREE.DoubleSide,
                                                      transparent: meshes.length > 1, opacity: meshes.length > 1 ? 0.7 : 1 });
    const mesh = new THREE.Mesh(geometry, material);
    scene.add(mesh);
    geometry.computeBoundingBox();
    bounds.union(geometry.boundingBox);
  }
  const centre = bounds.getCenter(new THREE.Vector3());
  const size = bounds.getSize(new THREE.Vector3()).length() || 1;
  const camera = new THREE.PerspectiveCamera(40, width / height, size / 100, size * 20);
  camera.position.copy(centre).add(new THREE.Vector3(size * 0.9, size * 0.6, size * 0.9));
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();
  const render = () => renderer.render(scene, camera);
  controls.addEventListener('change', render);
  // The view follows its box: a narrower window or a wider column resizes it.
  new ResizeObserver(() => {
    const w = root.clientWidth;
    const h = root.clientHeight;
    if (!w || !h) return;
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  }).observe(root);
  render();
  return { renderer, camera, controls, render };
}
