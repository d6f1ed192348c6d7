// The 3D view: a three.js scene with an orbit camera, soft lighting and a floor, showing
// the source (left) and the target (right) side by side, to scale, each with its garments.
// Meshes come as flat typed arrays (metres, Y up); garment positions can be replaced while
// a transfer runs.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export interface ViewMesh {
  name: string;
  positions: Float32Array;
  indices: Uint32Array;
}

export type Stage = 'source' | 'target';

const skin = new THREE.MeshStandardMaterial({ color: 0xd9b8a0, roughness: 0.75 });
const fabricColors = [0x3f6fb5, 0xb5473f, 0x4f9a6a, 0x9a7a3f, 0x7a4f9a];

function geometryOf(mesh: ViewMesh): THREE.BufferGeometry {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(mesh.positions.slice(), 3));
  geometry.setIndex(new THREE.BufferAttribute(mesh.indices, 1));
  geometry.computeVertexNormals();
  geometry.computeBoundingSphere();
  return geometry;
}

export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  private readonly controls: OrbitControls;
  private readonly stages: Record<Stage, THREE.Group> = { source: new THREE.Group(), target: new THREE.Group() };
  private readonly garments: Record<Stage, Map<string, THREE.Mesh>> = { source: new Map(), target: new Map() };
  private frameRequested = false;
  /** Set once the user moves the camera: from then on loading does not re-frame. */
  private userMoved = false;

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.domElement.setAttribute('data-testid', 'viewport-canvas');
    this.renderer.domElement.setAttribute('aria-label', '3D view: the source character on the left, the target on the right');
    this.renderer.domElement.tabIndex = 0;
    container.appendChild(this.renderer.domElement);

    this.scene.background = new THREE.Color(0xeef0f3);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 1.8);
    key.position.set(2, 4, 3);
    this.scene.add(key);
    const rim = new THREE.DirectionalLight(0xffffff, 0.6);
    rim.position.set(-3, 2, -2);
    this.scene.add(rim);
    this.scene.add(new THREE.GridHelper(4, 40, 0x9aa0aa, 0xc8ccd2));
    this.stages.source.position.x = -0.55;
    this.stages.target.position.x = 0.55;
    this.scene.add(this.stages.source, this.stages.target);

    this.camera.position.set(0.3, 1.1, 3.6);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0.85, 0);
    this.controls.listenToKeyEvents(this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestFrame());
    this.controls.addEventListener('start', () => (this.userMoved = true));
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  /** Replaces what a stage shows: a body and its garments. */
  showCharacter(stage: Stage, body: ViewMesh | null, garments: ViewMesh[] = []): void {
    const group = this.stages[stage];
    for (const child of [...group.children]) {
      group.remove(child);
      if (child instanceof THREE.Mesh) child.geometry.dispose();
    }
    this.garments[stage].clear();
    if (body) {
      const mesh = new THREE.Mesh(geometryOf(body), skin);
      mesh.name = body.name;
      group.add(mesh);
    }
    garments.forEach((g, i) => this.addGarment(stage, g, i));
    this.frame();
  }

  /** Adds or replaces one garment on a stage. */
  addGarment(stage: Stage, garment: ViewMesh, colorIndex = this.garments[stage].size): void {
    this.removeGarment(stage, garment.name);
    const material = new THREE.MeshStandardMaterial({
      color: fabricColors[colorIndex % fabricColors.length],
      roughness: 0.85,
      side: THREE.DoubleSide,
    });
    const mesh = new THREE.Mesh(geometryOf(garment), material);
    mesh.name = garment.name;
    this.stages[stage].add(mesh);
    this.garments[stage].set(garment.name, mesh);
    this.requestFrame();
  }

  removeGarment(stage: Stage, name: string): void {
    const old = this.garments[stage].get(name);
    if (!old) return;
    this.stages[stage].remove(old);
    old.geometry.dispose();
    this.garments[stage].delete(name);
  }

  /** Moves a shown garment's vertices (same count and order as when it was added). */
  updateGarment(stage: Stage, name: string, positions: Float32Array): boolean {
    const mesh = this.garments[stage].get(name);
    const attribute = mesh?.geometry.getAttribute('position') as THREE.BufferAttribute | undefined;
    if (!mesh || !attribute || attribute.array.length !== positions.length) return false;
    (attribute.array as Float32Array).set(positions);
    attribute.needsUpdate = true;
    mesh.geometry.computeVertexNormals();
    mesh.geometry.computeBoundingSphere();
    this.requestFrame();
    return true;
  }

  /** A cheap fingerprint of a garment's current positions (tests compare it over time). */
  garmentChecksum(stage: Stage, name: string): number | null {
    const attribute = this.garments[stage].get(name)?.geometry.getAttribute('position');
    if (!attribute) return null;
    let sum = 0;
    const array = attribute.array as Float32Array;
    for (let i = 0; i < array.length; i += 7) sum += array[i] * ((i % 13) + 1);
    return sum;
  }

  private frame(): void {
    if (this.userMoved) return this.requestFrame();
    const box = new THREE.Box3();
    for (const group of Object.values(this.stages)) box.expandByObject(group);
    if (box.isEmpty()) return this.requestFrame();
    const center = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const fit = Math.max(size.y, size.x / this.camera.aspect);
    const distance = (fit / (2 * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2)))) * 1.15;
    this.controls.target.copy(center);
    this.camera.position.set(center.x + distance * 0.15, center.y + size.y * 0.08, center.z + distance);
    this.controls.update();
    this.requestFrame();
  }

  private resize(): void {
    const { clientWidth: w, clientHeight: h } = this.container;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestFrame();
  }

  private requestFrame(): void {
    if (this.frameRequested) return;
    this.frameRequested = true;
    requestAnimationFrame(() => {
      this.frameRequested = false;
      this.renderer.render(this.scene, this.camera);
    });
  }
}
