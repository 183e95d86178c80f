// A QR code as an SVG image, for a phone's camera to read off the screen: error correction M
// (a scuffed or glaring screen still reads), the smallest version that holds the text, dark
// squares on white with the 4-module quiet zone the standard asks for.
import qrcode from 'qrcode-generator';

const kQuietModules = 4;
const kSvg = 'http://www.w3.org/2000/svg';

export function qrModules(text) {
  const qr = qrcode(0, 'M');
  qr.addData(text, 'Byte');
  qr.make();
  const size = qr.getModuleCount();
  return {size, isDark: (row, column) => qr.isDark(row, column)};
}

// `label` is the image's accessible name.
export function qrSvg(text, label) {
  const {size, isDark} = qrModules(text);
  const side = size + 2 * kQuietModules;
  const svg = document.createElementNS(kSvg, 'svg');
  svg.setAttribute('viewBox', `0 0 ${side} ${side}`);
  svg.setAttribute('role', 'img');
  svg.setAttribute('aria-label', label);
  svg.setAttribute('shape-rendering', 'crispEdges');
  const background = document.createElementNS(kSvg, 'rect');
  background.setAttribute('width', side);
  background.setAttribute('height', side);
  background.setAttribute('fill', '#fff');
  // One path of unit squares: thousands of rects would each be an element.
  let d = '';
  for (let row = 0; row < size; ++row)
    for (let column = 0; column < size; ++column)
      if (isDark(row, column)) d += `M${column + kQuietModules} ${row + kQuietModules}h1v1h-1z`;
  const dark = document.createElementNS(kSvg, 'path');
  dark.setAttribute('d', d);
  dark.setAttribute('fill', '#000');
  svg.append(background, dark);
  return svg;
}
