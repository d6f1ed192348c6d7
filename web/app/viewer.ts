// The 3D view: a three.js scene with an orbit camera, soft lighting and a floor, showing
// meshes given as flat typed arrays (metres, Y up).

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export interface ViewMesh {
  name: string;
  positions: Float32Array;
  indices: Uint32Array;
}

export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  private readonly controls: OrbitControls;
  private readonly content = new THREE.Group();
  private frameRequested = false;

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.domElement.setAttribute('data-testid', 'viewport-canvas');
    this.renderer.domElement.setAttribute('aria-label', '3D view of the loaded character');
    container.appendChild(this.renderer.domElement);

    this.scene.background = new THREE.Color(0xeef0f3);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 1.8);
    key.position.set(2, 4, 3);
    this.scene.add(key);
    const rim = new THREE.DirectionalLight(0xffffff, 0.6);
    rim.position.set(-3, 2, -2);
    this.scene.add(rim);
    const floor = new THREE.GridHelper(4, 40, 0x9aa0aa, 0xc8ccd2);
    this.scene.add(floor);
    this.scene.add(this.content);

    this.camera.position.set(0.6, 1.1, 3.2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0.85, 0);
    this.controls.addEventListener('change', () => this.requestFrame());
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  /** Replaces the shown meshes. */
  show(meshes: ViewMesh[]): void {
    for (const child of [...this.content.children]) {
      this.content.remove(child);
      if (child instanceof THREE.Mesh) child.geometry.dispose();
    }
    for (const m of meshes) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(m.positions, 3));
      geometry.setIndex(new THREE.BufferAttribute(m.indices, 1));
      geometry.computeVertexNormals();
      const material = new THREE.MeshStandardMaterial({ color: 0xd9b8a0, roughness: 0.75 });
      const mesh = new THREE.Mesh(geometry, material);
      mesh.name = m.name;
      this.content.add(mesh);
    }
    this.frame();
  }

  private frame(): void {
    const box = new THREE.Box3().setFromObject(this.content);
    if (box.isEmpty()) return this.requestFrame();
    const center = box.getCenter(new THREE.Vector3());
    const height = box.getSize(new THREE.Vector3()).y;
    this.controls.target.copy(center);
    const distance = height / (2 * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2))) * 1.25;
    this.camera.position.set(center.x + distance * 0.25, center.y + height * 0.1, center.z + distance);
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
