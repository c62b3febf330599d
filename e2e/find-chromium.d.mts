export declare const SYSTEM_NAMES: string[];
export declare const MISSING_MESSAGE: string;
/** The Chromium to use, or undefined; throws when CHROMIUM_PATH names no executable. */
export declare function findChromium(): string | undefined;
