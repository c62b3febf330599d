import { BoxSampler } from "./BoxSampler";
import { MaskImport } from "./MaskImport";
import { QueryCounts } from "./QueryCounts";
import { SamplingPanel } from "./SamplingPanel";
import type { QueryTools } from "./useQueryTools";

/** Below the player: counts, the sampler (masks or boxes) and the mask import. */
export function QueryWorkbench({ tools, onGo }: { tools: QueryTools; onGo: (t: number) => void }) {
  return (
    <div className="query-workbench">
      {tools.hasMasks ? <SamplingPanel tools={tools} /> : <BoxSampler tools={tools} onGo={onGo} />}
      <div className="workbench-side">
        <QueryCounts queries={tools.queries} objects={tools.objects} />
        <MaskImport tools={tools} />
      </div>
    </div>
  );
}
