/**
 * Work that must not stand between an input and the frame it paints: run it once the browser
 * has shown the next frame. A message posted from a requestAnimationFrame callback is handled
 * after that frame's paint, in a task of its own.
 */
export function afterPaint(fn: () => void): void {
  requestAnimationFrame(() => {
    const channel = new MessageChannel();
    channel.port1.onmessage = () => {
      channel.port1.close();
      fn();
    };
    channel.port2.postMessage(0);
  });
}

/**
 * `deliver` called with the latest value once after the next paint, however many values come
 * before it (key repeats faster than the page around the frame re-renders).
 */
export function afterPaintLatest<T>(deliver: (value: T) => void): (value: T) => void {
  let pending = false;
  let latest: T;
  return (value: T) => {
    latest = value;
    if (pending) return;
    pending = true;
    afterPaint(() => {
      pending = false;
      deliver(latest);
    });
  };
}
