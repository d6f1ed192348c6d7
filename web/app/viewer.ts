// The 3D view: a three.js scene with an orbit camera, soft lighting, shadows and a floor,
// showing named stages side by side, to scale, each a character with its garments: the
// source and the target, or in the comparison the target dressed by every method. Meshes
// come as flat typed arrays (metres, Y up); garment positions can be replaced while a
// transfer runs, and a garment can be painted with per-corner colours (the views).

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export interface ViewMesh {
  name: string;
  positions: Float32Array;
  indices: Uint32Array;
}

const skin = new THREE.MeshStandardMaterial({ color: 0xd9b8a0, roughness: 0.7, metalness: 0 });
const fabricColors = [0x3f6fb5, 0xb5473f, 0x4f9a6a, 0x9a7a3f, 0x7a4f9a];
/** Shortest time between two rendered frames, ms (a moving garment need not go faster). */
const minFrameMs = 50;
/** Centre-to-centre distance of two stages, metres. */
const stageSpacing = 0.95;

function geometryOf(mesh: ViewMesh): THREE.BufferGeometry {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(mesh.positions.slice(), 3));
  geometry.setIndex(new THREE.BufferAttribute(mesh.indices, 1));
  geometry.computeVertexNormals();
  geometry.computeBoundingSphere();
  return geometry;
}

interface ShownGarment {
  mesh: THREE.Mesh;
  /** The indexed geometry; a painted garment shows a non-indexed copy with colours. */
  indexed: THREE.BufferGeometry;
  color: number;
}

export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(32, 1, 0.01, 100);
  private readonly controls: OrbitControls;
  private readonly stages = new Map<string, THREE.Group>();
  private readonly garments = new Map<string, Map<string, ShownGarment>>();
  private readonly key: THREE.DirectionalLight;
  private order: string[] = [];
  private frameRequested = false;
  private lastFrameAt = -Infinity;
  /** Set once the user moves the camera: from then on loading does not re-frame. */
  private userMoved = false;
  /** Called after every rendered frame (captions follow the stages). */
  onRender: (() => void) | null = null;

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    // Shadows are redrawn when what is shown changes, not for every moving garment frame
    // (software WebGL on a busy machine would otherwise stall the page mid-transfer).
    this.renderer.shadowMap.autoUpdate = false;
    this.renderer.toneMapping = THREE.ACESFilmicToneMapping;
    this.renderer.toneMappingExposure = 1.05;
    this.renderer.domElement.setAttribute('data-testid', 'viewport-canvas');
    this.renderer.domElement.setAttribute('aria-label', '3D view (drag to orbit, arrow keys to pan, wheel to zoom)');
    this.renderer.domElement.tabIndex = 0;
    container.appendChild(this.renderer.domElement);

    this.scene.background = new THREE.Color(0xe9edf2);
    this.scene.fog = new THREE.Fog(0xe9edf2, 6, 14);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x9aa2ad, 1.5));
    this.key = new THREE.DirectionalLight(0xfff6ec, 2.2);
    this.key.position.set(1.6, 4, 2.6);
    this.key.castShadow = true;
    this.key.shadow.mapSize.set(1024, 1024);
    this.key.shadow.bias = -0.0005;
    this.key.shadow.radius = 4;
    this.scene.add(this.key, this.key.target);
    const rim = new THREE.DirectionalLight(0xdde8ff, 0.9);
    rim.position.set(-3, 2.5, -2.5);
    this.scene.add(rim);
    const floor = new THREE.Mesh(new THREE.CircleGeometry(6, 64), new THREE.MeshStandardMaterial({ color: 0xdfe3e8, roughness: 0.95 }));
    floor.rotation.x = -Math.PI / 2;
    floor.receiveShadow = true;
    this.scene.add(floor);
    const grid = new THREE.GridHelper(12, 60, 0xc3c9d1, 0xd2d7dd);
    grid.position.y = 0.001;
    this.scene.add(grid);

    this.camera.position.set(0.3, 1.1, 3.6);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0.85, 0);
    this.controls.maxPolarAngle = Math.PI * 0.52;
    this.controls.listenToKeyEvents(this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestFrame());
    this.controls.addEventListener('start', () => (this.userMoved = true));
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  private stage(name: string): THREE.Group {
    let group = this.stages.get(name);
    if (!group) {
      group = new THREE.Group();
      group.visible = false;
      this.stages.set(name, group);
      this.garments.set(name, new Map());
      this.scene.add(group);
    }
    return group;
  }

  /** Shows these stages, left to right, and hides the others. */
  layout(order: string[]): void {
    this.order = order;
    for (const [name, group] of this.stages) group.visible = order.includes(name);
    order.forEach((name, i) => (this.stage(name).position.x = (i - (order.length - 1) / 2) * stageSpacing));
    this.userMoved = false;
    this.frame();
  }

  /** Replaces what a stage shows: a body and its garments. */
  showCharacter(stage: string, body: ViewMesh | null, garments: ViewMesh[] = []): void {
    const group = this.stage(stage);
    for (const child of [...group.children]) {
      group.remove(child);
      if (child instanceof THREE.Mesh) child.geometry.dispose();
    }
    this.garments.get(stage)!.clear();
    if (body) {
      const mesh = new THREE.Mesh(geometryOf(body), skin);
      mesh.name = body.name;
      mesh.castShadow = mesh.receiveShadow = true;
      group.add(mesh);
    }
    garments.forEach((g, i) => this.addGarment(stage, g, i));
    this.frame();
  }

  /** Redraws the shadows on the next frame (after the garments have moved). */
  settle(): void {
    this.renderer.shadowMap.needsUpdate = true;
    this.requestFrame();
  }

  /** Adds or replaces one garment on a stage. */
  addGarment(stage: string, garment: ViewMesh, colorIndex = this.garments.get(stage)?.size ?? 0): void {
    this.removeGarment(stage, garment.name);
    const color = fabricColors[colorIndex % fabricColors.length];
    const material = new THREE.MeshStandardMaterial({ color, roughness: 0.8, side: THREE.DoubleSide });
    const geometry = geometryOf(garment);
    const mesh = new THREE.Mesh(geometry, material);
    mesh.name = garment.name;
    mesh.castShadow = mesh.receiveShadow = true;
    this.stage(stage).add(mesh);
    this.garments.get(stage)!.set(garment.name, { mesh, indexed: geometry, color });
    this.settle();
  }

  removeGarment(stage: string, name: string): void {
    const old = this.garments.get(stage)?.get(name);
    if (!old) return;
    this.stage(stage).remove(old.mesh);
    old.indexed.dispose();
    if (old.mesh.geometry !== old.indexed) old.mesh.geometry.dispose();
    this.garments.get(stage)!.delete(name);
  }

  /** Moves a shown garment's vertices (same count and order as when it was added). */
  updateGarment(stage: string, name: string, positions: Float32Array): boolean {
    const shown = this.garments.get(stage)?.get(name);
    const attribute = shown?.indexed.getAttribute('position') as THREE.BufferAttribute | undefined;
    if (!shown || !attribute || attribute.array.length !== positions.length) return false;
    this.paint(stage, name, null);
    (attribute.array as Float32Array).set(positions);
    attribute.needsUpdate = true;
    shown.indexed.computeVertexNormals();
    shown.indexed.computeBoundingSphere();
    this.requestFrame();
    return true;
  }

  /** A garment's current positions and triangles (null when not shown). */
  garmentMesh(stage: string, name: string): ViewMesh | null {
    const shown = this.garments.get(stage)?.get(name);
    if (!shown) return null;
    return {
      name,
      positions: shown.indexed.getAttribute('position').array as Float32Array,
      indices: shown.indexed.getIndex()!.array as Uint32Array,
    };
  }

  garmentNames(stage: string): string[] {
    return [...(this.garments.get(stage)?.keys() ?? [])];
  }

  /** The garment's fabric colour as linear RGB (the unpainted base of the views). */
  fabric(stage: string, name: string): [number, number, number] {
    const c = new THREE.Color(this.garments.get(stage)?.get(name)?.color ?? 0x888888);
    return [c.r, c.g, c.b];
  }

  /** Paints a garment with colours per triangle corner (linear RGB, 9 per triangle), or
   * back to its fabric colour with `null`. */
  paint(stage: string, name: string, cornerColors: Float32Array | null): void {
    const shown = this.garments.get(stage)?.get(name);
    if (!shown) return;
    const material = shown.mesh.material as THREE.MeshStandardMaterial;
    if (shown.mesh.geometry !== shown.indexed) shown.mesh.geometry.dispose();
    if (!cornerColors) {
      shown.mesh.geometry = shown.indexed;
      material.vertexColors = false;
      material.color.setHex(shown.color);
    } else {
      const flat = shown.indexed.toNonIndexed();
      flat.setAttribute('color', new THREE.BufferAttribute(cornerColors, 3));
      flat.computeVertexNormals();
      shown.mesh.geometry = flat;
      material.vertexColors = true;
      material.color.setHex(0xffffff);
    }
    material.needsUpdate = true;
    this.settle();
  }

  /** A cheap fingerprint of a garment's current positions (tests compare it over time). */
  garmentChecksum(stage: string, name: string): number | null {
    const attribute = this.garments.get(stage)?.get(name)?.indexed.getAttribute('position');
    if (!attribute) return null;
    let sum = 0;
    const array = attribute.array as Float32Array;
    for (let i = 0; i < array.length; i += 7) sum += array[i] * ((i % 13) + 1);
    return sum;
  }

  /** Where a stage's foot point is on screen, in CSS pixels from the view's left edge. */
  stageScreenX(stage: string): number | null {
    const group = this.stages.get(stage);
    if (!group?.visible) return null;
    const p = new THREE.Vector3().setFromMatrixPosition(group.matrixWorld).project(this.camera);
    return ((p.x + 1) / 2) * this.container.clientWidth;
  }

  private frame(): void {
    if (this.userMoved) return this.settle();
    const box = new THREE.Box3();
    for (const name of this.order) box.expandByObject(this.stage(name));
    if (box.isEmpty()) return this.settle();
    const center = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const fit = Math.max(size.y, size.x / this.camera.aspect);
    const distance = (fit / (2 * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2)))) * 1.2;
    this.controls.target.copy(center);
    this.camera.position.set(center.x + distance * 0.12, center.y + size.y * 0.12, center.z + distance);
    this.controls.update();
    // The shadow camera covers the shown stages.
    const half = Math.max(size.x, size.z, 1) * 0.75;
    const shadow = this.key.shadow.camera;
    [shadow.left, shadow.right, shadow.bottom, shadow.top] = [-half, half, -half, half];
    shadow.updateProjectionMatrix();
    this.key.target.position.set(center.x, 0, center.z);
    this.key.position.set(center.x + 1.6, 4, center.z + 2.6);
    this.settle();
  }

  private resize(): void {
    const { clientWidth: w, clientHeight: h } = this.container;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.frame();
  }

  /** Renders on the next animation frame, at most every `minFrameMs`. */
  private requestFrame(): void {
    if (this.frameRequested) return;
    this.frameRequested = true;
    const wait = Math.max(0, this.lastFrameAt + minFrameMs - performance.now());
    setTimeout(
      () =>
        requestAnimationFrame(() => {
          this.frameRequested = false;
          this.lastFrameAt = performance.now();
          this.renderer.render(this.scene, this.camera);
          this.onRender?.();
        }),
      wait,
    );
  }
}
