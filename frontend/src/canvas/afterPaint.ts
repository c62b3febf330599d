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
 * before it (key repeats faster than the page around the frame re-renders). With `minGapMs`, at
 * most once in that long: a value coming sooner after a delivery waits out the gap (a held key's
 * 30 repeats a second re-render the page around the frame 1000 / minGapMs times a second), and
 * the last value is always delivered.
 */
export function afterPaintLatest<T>(deliver: (value: T) => void, minGapMs = 0): (value: T) => void {
  let pending = false;
  let latest: T;
  let last = -Infinity;
  const run = () => {
    afterPaint(() => {
      pending = false;
      last = performance.now();
      deliver(latest);
    });
  };
  return (value: T) => {
    latest = value;
    if (pending) return;
    pending = true;
    const wait = last + minGapMs - performance.now();
    if (wait > 0) setTimeout(run, wait);
    else run();
  };
}
