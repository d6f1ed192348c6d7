// The documentation pictures' renderer, driven headless by scripts/pictures.mjs (which
// describes each picture as a `Sheet` and writes the PNG this returns into docs/).
//
// A scene sheet is a grid of cells; a cell shows one set of glTF files (a character, a
// character and its garments) from one or more views side by side. Every view uses an
// orthographic camera at the sheet's one scale (pixels per metre), tilted slightly down so
// the floor and the shadows show: what is taller in the picture is taller in the file.
// A pattern sheet draws SVG patterns (true scale, mm) side by side at one scale.

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

export type View = 'front' | 'side' | 'back' | 'three-quarter';

export interface SceneCell {
  /** URLs of the .glb files shown together (a body and its garments). */
  models: string[];
  views: View[];
  /** Lines drawn above the cell; the first in bold. */
  label?: string[];
}

export interface SceneSheet {
  kind: 'scene';
  title: string;
  caption?: string[];
  rows: SceneCell[][];
  pixelsPerMetre: number;
  /** Height lines every 0.5 m across each row, labelled on the left. */
  ruler?: boolean;
}

export interface PatternView {
  /** URL of an SVG whose width and height are in mm with a matching viewBox. */
  svg: string;
  label: string[];
  pixelsPerMillimetre: number;
  /** Shows only this panel (the `data-panel` of its group) and its surroundings. */
  panel?: string;
}

export interface PatternSheet {
  kind: 'patterns';
  title: string;
  caption?: string[];
  views: PatternView[];
}

export type Sheet = SceneSheet | PatternSheet;

declare global {
  interface Window {
    pictures: { render(sheet: Sheet): Promise<string> };
  }
}

// Layout in CSS pixels; the 3D views are rendered at `supersampling` times that and
// filtered down, which antialiases independently of the GPU (here SwiftShader).
const supersampling = 2;
const margin = 24;
const titleHeight = 34;
const lineHeight = 18;
const rulerWidth = 44;
const floorBelowMetres = 0.1;
const headroomMetres = 0.05;
const viewGapMetres = 0.1;
const shadowRoomMetres = 0.25;
const cellGapPixels = 18;
const tilt = THREE.MathUtils.degToRad(8);
const background = '#f4f5f7';
const ink = '#22252b';
const font = '"Liberation Sans", "DejaVu Sans", sans-serif';

/** Rotation of a model about the vertical axis for each view (the model faces +Z). */
const viewRotation: Record<View, number> = {
  front: 0,
  'three-quarter': -Math.PI / 4,
  side: -Math.PI / 2,
  back: Math.PI,
};

const loader = new GLTFLoader();
const loaded = new Map<string, Promise<THREE.Group>>();

/**
 * Vertex normals averaged over all vertices at the same position, so the panels' UV seams
 * (where vertices are split) shade smoothly like sewn fabric.
 */
function weldedNormals(geometry: THREE.BufferGeometry): THREE.BufferAttribute {
  const position = geometry.getAttribute('position');
  const index = geometry.getIndex();
  const slot = new Uint32Array(position.count);
  const slots = new Map<string, number>();
  for (let v = 0; v < position.count; v++) {
    const key = `${Math.round(position.getX(v) * 1e5)},${Math.round(position.getY(v) * 1e5)},${Math.round(position.getZ(v) * 1e5)}`;
    let s = slots.get(key);
    if (s === undefined) slots.set(key, (s = slots.size));
    slot[v] = s;
  }
  const sum = new Float64Array(slots.size * 3);
  const triangleCount = index ? index.count / 3 : position.count / 3;
  const a = new THREE.Vector3();
  const b = new THREE.Vector3();
  const c = new THREE.Vector3();
  for (let t = 0; t < triangleCount; t++) {
    const corners = [0, 1, 2].map((k) => (index ? index.getX(3 * t + k) : 3 * t + k));
    a.fromBufferAttribute(position, corners[0]);
    b.fromBufferAttribute(position, corners[1]);
    c.fromBufferAttribute(position, corners[2]);
    // (b − a) × (c − a): the face normal weighted by twice the triangle's area.
    c.sub(a);
    b.sub(a).cross(c);
    for (const corner of corners) {
      const s = slot[corner] * 3;
      sum[s] += b.x;
      sum[s + 1] += b.y;
      sum[s + 2] += b.z;
    }
  }
  const normals = new Float32Array(position.count * 3);
  for (let v = 0; v < position.count; v++) {
    const s = slot[v] * 3;
    const length = Math.hypot(sum[s], sum[s + 1], sum[s + 2]) || 1;
    normals.set([sum[s] / length, sum[s + 1] / length, sum[s + 2] / length], v * 3);
  }
  return new THREE.BufferAttribute(normals, 3);
}

/**
 * Loads a .glb as plain meshes at their stored (rest pose) positions: skinned meshes are
 * shown exactly as their vertices are written, without evaluating the skeleton.
 */
function loadModel(url: string): Promise<THREE.Group> {
  let model = loaded.get(url);
  if (!model) {
    model = loader.loadAsync(url).then((gltf) => {
      const group = new THREE.Group();
      gltf.scene.updateMatrixWorld(true);
      gltf.scene.traverse((object) => {
        if (!(object instanceof THREE.Mesh)) return;
        const geometry = new THREE.BufferGeometry();
        geometry.setAttribute('position', object.geometry.getAttribute('position'));
        if (object.geometry.getIndex()) geometry.setIndex(object.geometry.getIndex());
        geometry.setAttribute('normal', weldedNormals(geometry));
        geometry.applyMatrix4(object.matrixWorld);
        const source = object.material as THREE.MeshStandardMaterial;
        const material = new THREE.MeshStandardMaterial({
          color: source.color,
          roughness: source.roughness,
          metalness: source.metalness,
          side: object.userData.role === 'body' ? THREE.FrontSide : THREE.DoubleSide,
        });
        const mesh = new THREE.Mesh(geometry, material);
        mesh.castShadow = true;
        group.add(mesh);
      });
      if (group.children.length === 0) throw new Error(`pictures: ${url} has no mesh`);
      return group;
    });
    loaded.set(url, model);
  }
  return model;
}

interface PlacedView {
  object: THREE.Group;
  /** Horizontal centre and width of the view's slot, and its top, in metres. */
  centreX: number;
  width: number;
  top: number;
}

async function placeView(models: string[], view: View): Promise<PlacedView> {
  const object = new THREE.Group();
  for (const model of await Promise.all(models.map(loadModel))) object.add(model.clone());
  object.rotation.y = viewRotation[view];
  object.updateMatrixWorld(true);
  const box = new THREE.Box3().setFromObject(object);
  return { object, centreX: (box.min.x + box.max.x) / 2, width: box.max.x - box.min.x + viewGapMetres, top: box.max.y };
}

/**
 * One row of a sheet is one scene: the views stand side by side on one floor, lit by the
 * same lights, so their shadows fall across the row as they would in a studio.
 */
class RowRenderer {
  private readonly renderer = new THREE.WebGLRenderer({ antialias: true, alpha: true, preserveDrawingBuffer: true });
  private readonly scene = new THREE.Scene();
  private readonly key = new THREE.DirectionalLight(0xffffff, 2.0);
  private readonly fill = new THREE.DirectionalLight(0xffffff, 0.55);
  private readonly rim = new THREE.DirectionalLight(0xffffff, 0.5);

  constructor() {
    this.renderer.setPixelRatio(1);
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    // Transparent: the sheet's background and ruler show through around the figures.
    this.renderer.setClearColor(0x000000, 0);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d929c, 1.3));
    this.key.castShadow = true;
    this.key.shadow.mapSize.set(4096, 2048);
    this.key.shadow.radius = 4;
    this.key.shadow.bias = -0.0005;
    for (const light of [this.key, this.fill, this.rim]) this.scene.add(light, light.target);
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(200, 60), new THREE.ShadowMaterial({ opacity: 0.2 }));
    floor.rotation.x = -Math.PI / 2;
    floor.receiveShadow = true;
    this.scene.add(floor);
  }

  /**
   * Renders views placed at the given horizontal centres (metres from the row's left edge)
   * into a canvas `width` metres wide and `top` + the floor band high.
   */
  render(views: { view: PlacedView; x: number }[], width: number, top: number, pixelsPerMetre: number): HTMLCanvasElement {
    const row = new THREE.Group();
    for (const { view, x } of views) {
      const holder = new THREE.Group();
      holder.position.x = x - view.centreX;
      holder.add(view.object);
      row.add(holder);
    }
    const centre = width / 2;
    this.key.position.set(centre - 0.5, 5, 3);
    this.fill.position.set(centre + 2.2, 1.4, 1.6);
    this.rim.position.set(centre + 0.6, 2.2, -3);
    for (const light of [this.key, this.fill, this.rim]) light.target.position.set(centre, 0.8, 0);
    // The key light's shadow camera covers the whole row (light space is nearly world x).
    Object.assign(this.key.shadow.camera, { left: -centre - 0.5, right: centre + 0.5, top: 2.5, bottom: -2.5, near: 0.5, far: 12 });
    this.key.shadow.camera.updateProjectionMatrix();
    this.renderer.setSize(Math.round(width * pixelsPerMetre) * supersampling, Math.round((top + floorBelowMetres) * pixelsPerMetre) * supersampling, false);
    const target = new THREE.Vector3(centre, 0, 0);
    const camera = new THREE.OrthographicCamera(-centre, centre, top, -floorBelowMetres, 0.1, 60);
    camera.position.copy(target).add(new THREE.Vector3(0, Math.sin(tilt), Math.cos(tilt)).multiplyScalar(20));
    camera.lookAt(target);
    this.scene.add(row);
    this.renderer.render(this.scene, camera);
    this.scene.remove(row);
    for (const { view } of views) view.object.removeFromParent();
    return this.renderer.domElement;
  }
}

let rowRenderer: RowRenderer | null = null;

function newCanvas(width: number, height: number, fill: string): CanvasRenderingContext2D {
  const canvas = document.createElement('canvas');
  canvas.width = width;
  canvas.height = height;
  const context = canvas.getContext('2d');
  if (!context) throw new Error('pictures: no 2D canvas');
  context.fillStyle = fill;
  context.fillRect(0, 0, width, height);
  context.imageSmoothingEnabled = true;
  context.imageSmoothingQuality = 'high';
  return context;
}

function drawLines(context: CanvasRenderingContext2D, lines: string[], x: number, y: number, align: CanvasTextAlign): void {
  context.textAlign = align;
  context.textBaseline = 'top';
  lines.forEach((line, i) => {
    context.font = i === 0 ? `bold 15px ${font}` : `13px ${font}`;
    context.fillStyle = i === 0 ? ink : '#4a4f58';
    context.fillText(line, x, y + i * lineHeight);
  });
}

function drawTitle(context: CanvasRenderingContext2D, title: string, x: number): void {
  context.textAlign = 'left';
  context.textBaseline = 'top';
  context.font = `bold 19px ${font}`;
  context.fillStyle = ink;
  context.fillText(title, x, margin);
}

function drawCaption(context: CanvasRenderingContext2D, caption: string[], x: number, bottom: number): void {
  context.textAlign = 'left';
  context.textBaseline = 'top';
  context.font = `13px ${font}`;
  context.fillStyle = '#4a4f58';
  caption.forEach((line, i) => context.fillText(line, x, bottom - (caption.length - i) * lineHeight));
}

async function renderScene(sheet: SceneSheet): Promise<HTMLCanvasElement> {
  rowRenderer ??= new RowRenderer();
  const ppm = sheet.pixelsPerMetre;
  const placed = await Promise.all(sheet.rows.map((row) => Promise.all(row.map((cell) => Promise.all(cell.views.map((view) => placeView(cell.models, view)))))));
  // The v-th view of column c is as wide as the widest in any row, so the rows line up.
  const columnCount = Math.max(...sheet.rows.map((row) => row.length));
  const slotWidths: number[][] = Array.from({ length: columnCount }, () => []);
  placed.forEach((row) =>
    row.forEach((views, c) =>
      views.forEach((view, v) => {
        slotWidths[c][v] = Math.max(slotWidths[c][v] ?? 0, view.width);
      }),
    ),
  );
  const cellGapMetres = cellGapPixels / ppm;
  const cellWidths = slotWidths.map((widths) => widths.reduce((s, w) => s + w, 0));
  // The key light is left of the camera: room on the right for the last figure's shadow.
  const rowWidth = cellWidths.reduce((s, w) => s + w, 0) + cellGapMetres * (columnCount - 1) + shadowRoomMetres;
  const rowTops = placed.map((row) => Math.max(...row.flat().map((view) => view.top)) + headroomMetres);
  const labelHeights = sheet.rows.map((row) => Math.max(0, ...row.map((cell) => cell.label?.length ?? 0)) * lineHeight + 6);
  const rowHeights = rowTops.map((top) => Math.round((top + floorBelowMetres) * ppm));
  const left = margin + (sheet.ruler ? rulerWidth : 0);
  const captionHeight = (sheet.caption?.length ?? 0) * lineHeight;
  const width = left + Math.round(rowWidth * ppm) + margin;
  const height =
    margin + titleHeight + rowHeights.reduce((s, h) => s + h, 0) + labelHeights.reduce((s, h) => s + h, 0) + captionHeight + margin + 8;
  const context = newCanvas(width, height, background);
  drawTitle(context, sheet.title, margin);

  let y = margin + titleHeight;
  for (let r = 0; r < sheet.rows.length; r++) {
    const labelTop = y;
    y += labelHeights[r];
    if (sheet.ruler) {
      // A line at height h on the characters' centre plane lies h·cos(tilt) above the floor point.
      context.font = `12px ${font}`;
      context.textAlign = 'right';
      context.textBaseline = 'middle';
      for (let h = 0; h <= rowTops[r]; h += 0.5) {
        const lineY = Math.round(y + (rowTops[r] - h * Math.cos(tilt)) * ppm) + 0.5;
        context.fillStyle = '#7a808a';
        context.fillText(`${h.toFixed(1)} m`, left - 6, lineY);
        context.fillStyle = '#d5d8de';
        context.fillRect(left, lineY - 0.5, width - left - margin, 1);
      }
    }
    // Each view stands centred in its slot.
    const views: { view: PlacedView; x: number }[] = [];
    let cellLeft = 0;
    for (let c = 0; c < columnCount; c++) {
      const cell = sheet.rows[r][c];
      if (cell?.label) drawLines(context, cell.label, left + (cellLeft + cellWidths[c] / 2) * ppm, labelTop, 'center');
      let slotLeft = cellLeft;
      (placed[r][c] ?? []).forEach((view, v) => {
        views.push({ view, x: slotLeft + slotWidths[c][v] / 2 });
        slotLeft += slotWidths[c][v];
      });
      cellLeft += cellWidths[c] + cellGapMetres;
    }
    const image = rowRenderer.render(views, rowWidth, rowTops[r], ppm);
    context.drawImage(image, left, y, Math.round(rowWidth * ppm), rowHeights[r]);
    y += rowHeights[r];
  }
  if (sheet.caption) drawCaption(context, sheet.caption, margin, height - margin);
  return context.canvas;
}

interface Rectangle {
  x: number;
  y: number;
  width: number;
  height: number;
}

/** An SVG as an image, and the part of it (in mm) to draw. */
async function loadSvg(view: PatternView): Promise<{ image: HTMLImageElement; sheetMm: Rectangle; shownMm: Rectangle }> {
  const response = await fetch(view.svg);
  if (!response.ok) throw new Error(`pictures: ${view.svg}: HTTP ${response.status}`);
  const text = await response.text();
  const svg = new DOMParser().parseFromString(text, 'image/svg+xml').documentElement;
  const millimetres = (attribute: string) => {
    const value = svg.getAttribute(attribute) ?? '';
    if (!value.endsWith('mm')) throw new Error(`pictures: ${view.svg}: ${attribute}="${value}" is not in mm`);
    return Number.parseFloat(value);
  };
  const sheetMm = { x: 0, y: 0, width: millimetres('width'), height: millimetres('height') };
  let shownMm = sheetMm;
  if (view.panel) {
    // The panel's extent in user units (mm): measured on the SVG laid out in the page.
    const holder = document.createElement('div');
    holder.style.cssText = 'position:absolute;left:0;top:0;visibility:hidden';
    holder.append(document.importNode(svg, true));
    document.body.append(holder);
    const group = [...holder.querySelectorAll<SVGGElement>('g[data-panel]')].find((g) => g.dataset.panel === view.panel);
    if (!group) throw new Error(`pictures: ${view.svg} has no panel "${view.panel}"`);
    const box = group.getBBox();
    holder.remove();
    const around = 6;
    shownMm = { x: box.x - around, y: box.y - around, width: box.width + 2 * around, height: box.height + 2 * around };
  }
  const image = new Image();
  image.src = URL.createObjectURL(new Blob([text], { type: 'image/svg+xml' }));
  await image.decode();
  return { image, sheetMm, shownMm };
}

async function renderPatterns(sheet: PatternSheet): Promise<HTMLCanvasElement> {
  const svgs = await Promise.all(sheet.views.map(loadSvg));
  const labelHeight = Math.max(...sheet.views.map((view) => view.label.length)) * lineHeight + 8;
  const sizes = svgs.map((svg, i) => ({
    width: Math.round(svg.shownMm.width * sheet.views[i].pixelsPerMillimetre),
    height: Math.round(svg.shownMm.height * sheet.views[i].pixelsPerMillimetre),
  }));
  const drawHeight = Math.max(...sizes.map((size) => size.height));
  const captionHeight = (sheet.caption?.length ?? 0) * lineHeight;
  const gap = cellGapPixels * 2;
  const width = margin * 2 + sizes.reduce((s, size) => s + Math.max(size.width, 200), 0) + gap * (svgs.length - 1);
  const height = margin + titleHeight + labelHeight + drawHeight + captionHeight + margin + 12;
  const context = newCanvas(width, height, '#ffffff');
  drawTitle(context, sheet.title, margin);
  let x = margin;
  svgs.forEach((svg, i) => {
    const top = margin + titleHeight;
    drawLines(context, sheet.views[i].label, x, top, 'left');
    const drawTop = top + labelHeight;
    // The image's pixels per mm: its natural size is the SVG's size in CSS pixels.
    const imagePerMm = svg.image.naturalWidth / svg.sheetMm.width;
    const { x: sx, y: sy, width: sw, height: sh } = svg.shownMm;
    context.drawImage(svg.image, sx * imagePerMm, sy * imagePerMm, sw * imagePerMm, sh * imagePerMm, x, drawTop, sizes[i].width, sizes[i].height);
    context.strokeStyle = '#c9ccd2';
    context.strokeRect(x + 0.5, drawTop + 0.5, sizes[i].width - 1, sizes[i].height - 1);
    x += Math.max(sizes[i].width, 200) + gap;
  });
  if (sheet.caption) drawCaption(context, sheet.caption, margin, height - margin);
  return context.canvas;
}

window.pictures = {
  async render(sheet: Sheet): Promise<string> {
    const canvas = sheet.kind === 'scene' ? await renderScene(sheet) : await renderPatterns(sheet);
    return canvas.toDataURL('image/png');
  },
};
