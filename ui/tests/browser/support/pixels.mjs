// What a screenshot shows, decoded in the page (no image library needed in node): the share of a
// region's pixels that are coloured (the stage's background is a near-grey gradient; a body,
// skin-toned, and a garment are not), and the colour at given points; the text of a QR code in it.
// The picture is decoded as an image, which the station's Content-Security-Policy allows.
import jsQR from 'jsqr';

export async function inspectScreenshot(page, png, {region, points = []}) {
  return page.evaluate(async ({base64, region, points}) => {
    const image = new Image();  // img-src allows data: URLs; connect-src (fetch) does not
    image.src = `data:image/png;base64,${base64}`;
    await image.decode();
    const bitmap = await createImageBitmap(image);
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const g = canvas.getContext('2d');
    g.drawImage(bitmap, 0, 0);
    const {x, y, width, height} = region;
    const data = g.getImageData(x, y, width, height).data;
    let coloured = 0;
    for (let i = 0; i < data.length; i += 4)
      if (Math.max(data[i], data[i + 1], data[i + 2]) - Math.min(data[i], data[i + 1], data[i + 2]) > 30) ++coloured;
    const colours = points.map(([px, py]) => [...g.getImageData(Math.round(px), Math.round(py), 1, 1).data.slice(0, 3)]);
    return {coloured: coloured / (width * height), colours};
  }, {base64: png.toString('base64'), region, points});
}

// The text of the QR code in a screenshot, read from its pixels as a phone's camera would (jsQR);
// null where none can be read.
export async function readQrCode(page, png) {
  const {width, height, rgba} = await page.evaluate(async (base64) => {
    const image = new Image();  // img-src allows data: URLs; connect-src (fetch) does not
    image.src = `data:image/png;base64,${base64}`;
    await image.decode();
    const bitmap = await createImageBitmap(image);
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const g = canvas.getContext('2d');
    g.drawImage(bitmap, 0, 0);
    const data = g.getImageData(0, 0, bitmap.width, bitmap.height).data;
    let binary = '';
    for (let i = 0; i < data.length; i += 0x8000) binary += String.fromCharCode(...data.subarray(i, i + 0x8000));
    return {width: bitmap.width, height: bitmap.height, rgba: btoa(binary)};
  }, png.toString('base64'));
  const code = jsQR(new Uint8ClampedArray(Buffer.from(rgba, 'base64')), width, height);
  return code ? code.data : null;
}
