// A tiny event bus shared by the views: the cursor (a chute length) and the
// highlighted stretch (a danger zone) travel through it.
export function createBus() {
  const handlers = new Map();
  return {
    on(name, fn) {
      if (!handlers.has(name)) handlers.set(name, []);
      handlers.get(name).push(fn);
    },
    emit(name, value) {
      for (const fn of handlers.get(name) || []) fn(value);
    },
  };
}
