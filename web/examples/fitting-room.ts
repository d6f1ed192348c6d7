// A minimal fitting room that embeds Regrade through its public API only
// (web/lib/index.ts, the package's main export): pick a size, see the garment on the body.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { transferGarment } from '../lib/index.js';

const bytes = async (path: string) => new Uint8Array(await (await fetch(`../${path}`)).arrayBuffer());
const manifest = await (await fetch('../manifest.json')).json();
const source = manifest.characters.find((c: { source?: boolean }) => c.source);
const garmentFile = manifest.garments?.find((g: { demo?: boolean }) => g.demo)?.file ?? 'baselines/woman/helper-skirt.glb';
const [sourceBytes, garmentBytes] = await Promise.all([bytes(source.file), bytes(garmentFile)]);

const stage = document.getElementById('stage')!;
const status = document.getElementById('status')!;
const select = document.getElementById('size') as HTMLSelectElement;
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
stage.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f1ec);
scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2));
const camera = new THREE.PerspectiveCamera(30, 1, 0.05, 20);
camera.position.set(0, 1, 4.2);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 0.85, 0);
controls.update();
const resize = () => {
  renderer.setSize(stage.clientWidth, stage.clientHeight, false);
  camera.aspect = stage.clientWidth / stage.clientHeight;
  camera.updateProjectionMatrix();
};
new ResizeObserver(resize).observe(stage);
renderer.setAnimationLoop(() => renderer.render(scene, camera));

const loader = new GLTFLoader();
const parse = (data: Uint8Array) => loader.parseAsync(data.slice().buffer as ArrayBuffer, '');
let shown: THREE.Object3D[] = [];

async function tryOn(id: string) {
  const target = manifest.characters.find((c: { id: string }) => c.id === id);
  status.textContent = `Fitting on ${target.name}…`;
  document.body.dataset.state = 'fitting';
  const targetBytes = await bytes(target.file);
  const { glb, report } = await transferGarment({ source: sourceBytes, target: targetBytes, garments: [garmentBytes], options: { baselines: false, patterns: false } });
  const [body, garment] = await Promise.all([parse(targetBytes), parse(glb)]);
  for (const o of shown) scene.remove(o);
  shown = [body.scene, garment.scene];
  scene.add(...shown);
  status.textContent = `${target.name}: ${report.garments.map((g) => `${g.name} fitted`).join(', ')}`;
  document.body.dataset.state = 'fitted';
}

for (const c of manifest.characters) select.add(new Option(c.name, c.id));
select.value = manifest.characters.find((c: { id: string }) => c.id === 'man')?.id ?? source.id;
select.addEventListener('change', () => void tryOn(select.value));
await tryOn(select.value);
