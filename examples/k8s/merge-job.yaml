# The merge step after examples/k8s/indexed-job.yaml: Kubernetes has no job dependencies, so wait
# for the indexed Job to complete, then apply this one:
#   kubectl apply -f examples/k8s/indexed-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/auger-sweep
#   kubectl apply -f examples/k8s/merge-job.yaml
# `auger merge` refuses (naming the missing indices, writing nothing) if a shard failed: rerun
# those indices (a Job with completions/indexes limited to them) and apply this again.
# Not tested here: these machines have no Kubernetes.
apiVersion: batch/v1
kind: Job
metadata:
  name: auger-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: auger:latest
          command: ["sh", "-c"]
          args:
            - auger merge /data/shards/* --out /data/results
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: auger-data }
