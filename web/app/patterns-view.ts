// The patterns view: the job's SVG (graded panels at true scale, with the source panels
// drawn under them as dashed outlines, §5.5) parsed and placed in the page, scaled to fit.

export function showPatterns(container: HTMLElement, svg: string | undefined): number {
  const figure = container.querySelector<HTMLElement>('.patterns-figure')!;
  figure.replaceChildren();
  if (!svg) {
    figure.textContent = 'No patterns: the garment has no source patterns (texture coordinates).';
    return 0;
  }
  // Our own solver's output, parsed as SVG (not HTML) so nothing in it can run.
  const parsed = new DOMParser().parseFromString(svg, 'image/svg+xml');
  const root = parsed.documentElement;
  if (!(root instanceof SVGSVGElement)) {
    figure.textContent = 'The patterns could not be read.';
    return 0;
  }
  const element = document.importNode(root, true);
  element.setAttribute('role', 'img');
  element.setAttribute('aria-label', 'Graded pattern panels over the source panels');
  element.removeAttribute('width');
  element.removeAttribute('height');
  element.setAttribute('preserveAspectRatio', 'xMidYMid meet');
  figure.appendChild(element);
  return element.querySelectorAll('g[data-panel]').length;
}
